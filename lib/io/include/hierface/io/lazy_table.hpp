// A model-file table fetched on first use (issue 12: read only what a
// pipeline uses). Loading a model checks each large table's header —
// present, of the shape and element type it must have, so such damage is
// an error at load as before — and reads none of its values; the first
// get() maps (or reads) them (ModelReader::floatTable), so a pipeline that
// never uses, say, the face's grey-level basis never reads a byte of it.
// Damage found only then (values that cannot be read or are not where the
// header says) is an hf::FormatError naming the file and dataset when the
// table is needed, and on every get() after that.
//
// A table may also be derived on first use (a function computing it, e.g.
// from other tables, for files that do not store it).
//
// The pending table keeps a copy of the ModelReader (the open file) or its
// function; it is dropped once fetched.
//
// Thread safety: get() may be called from several threads at once; copies
// share the fetched table.
#pragma once

#include "hierface/io/model_file.hpp"
#include "hierface/io/table.hpp"

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <utility>

namespace hf::io {

template <typename T>
class LazyTable {
public:
    LazyTable() : state_(std::make_shared<State>()) { state_->done = true; }  // the empty table
    // A table already in memory (built, or loaded eagerly).
    explicit LazyTable(Table<T> table) : LazyTable() { state_->table = std::move(table); }
    // Dataset `path` of `reader`, which must be rows × cols (-1: any).
    LazyTable(const ModelReader& reader, std::string path, int rows, int cols) : state_(std::make_shared<State>())
    {
        if constexpr (std::is_same_v<T, float>)
            reader.checkFloatTable(path, rows, cols);
        else if constexpr (std::is_same_v<T, std::uint16_t>)
            reader.checkHalfTable(path, rows, cols);
        else
            reader.checkInt8Table(path, rows, cols);
        state_->make = [reader, path = std::move(path), rows, cols] { return fetch(reader, path, rows, cols); };
    }
    // Computed by `make` on first use (its exceptions propagate, as above).
    explicit LazyTable(std::function<Table<T>()> make) : state_(std::make_shared<State>())
    {
        state_->make = std::move(make);
    }

    const Table<T>& get() const
    {
        State& s = *state_;
        const std::lock_guard<std::mutex> g(s.lock);
        if (!s.done) {
            s.table = s.make();  // throws: stays pending, fails again next time
            s.done = true;
            s.make = nullptr;
        }
        return s.table;
    }
    // Whether the table has been read (or was never in a file).
    bool fetched() const
    {
        const std::lock_guard<std::mutex> g(state_->lock);
        return state_->done;
    }

private:
    static Table<T> fetch(const ModelReader& r, const std::string& p, int rows, int cols)
    {
        if constexpr (std::is_same_v<T, float>) {
            return r.floatTable(p, rows, cols);
        } else if constexpr (std::is_same_v<T, std::uint16_t>) {
            return r.halfTable(p, rows, cols);  // float16 bit patterns
        } else {
            static_assert(std::is_same_v<T, std::int8_t>, "lazy tables hold float, float16 or int8");
            return r.int8Table(p, rows, cols);
        }
    }

    struct State {
        std::mutex lock;
        bool done = false;
        Table<T> table;
        std::function<Table<T>()> make;
    };
    std::shared_ptr<State> state_;
};

}  // namespace hf::io
