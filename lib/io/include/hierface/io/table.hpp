// Read-only row-major tables whose storage is shared (issue 12: fast model
// load). A table is an Eigen::Map over memory it keeps alive: its own heap
// copy (tables built in memory, or read from datasets that cannot be
// mapped), or a read-only mapping of the model file (ModelReader::table:
// contiguous float32 / int8 datasets are used where they lie on disk, so
// loading copies and converts nothing, and only the pages a pipeline
// touches are ever read).
//
// Copies share the storage; tables are immutable, so that is safe from any
// thread. A mapped table stays valid after its ModelReader is gone and when
// the file is replaced (model writers rename a new file over the old one;
// the mapping keeps the old file). Truncating a mapped file in place is
// not supported (reads of the lost pages would fault).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <new>
#include <utility>

namespace hf::io {

template <typename T>
using RowMatrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

template <typename T>
class Table : public Eigen::Map<const RowMatrix<T>> {
    using Base = Eigen::Map<const RowMatrix<T>>;

public:
    Table() : Base(nullptr, 0, 0) {}
    // Takes over a matrix built in memory.
    explicit Table(RowMatrix<T> owned) : Base(nullptr, 0, 0)
    {
        auto keep = std::make_shared<RowMatrix<T>>(std::move(owned));
        reset(keep, keep->data(), keep->rows(), keep->cols());
    }
    // A view of `rows` × `cols` values at `data`, kept alive by `owner`.
    Table(std::shared_ptr<const void> owner, const T* data, Eigen::Index rows, Eigen::Index cols) : Base(nullptr, 0, 0)
    {
        reset(std::move(owner), data, rows, cols);
    }
    Table(const Table& o) : Base(nullptr, 0, 0) { reset(o.owner_, o.data(), o.rows(), o.cols()); }
    // Eigen's Map assigns coefficients; a table re-points instead.
    Table& operator=(const Table& o)
    {
        if (this != &o) reset(o.owner_, o.data(), o.rows(), o.cols());
        return *this;
    }

    bool empty() const { return this->size() == 0; }

private:
    void reset(std::shared_ptr<const void> owner, const T* data, Eigen::Index rows, Eigen::Index cols)
    {
        owner_ = std::move(owner);
        // Re-seating a Map is done by constructing it again in place (the
        // Eigen documentation's "changing the mapped array"); Map has a
        // trivial destructor.
        new (static_cast<Base*>(this)) Base(rows * cols != 0 ? data : nullptr, rows, cols);
    }
    std::shared_ptr<const void> owner_;
};

using FloatTable = Table<float>;
using Int8Table = Table<std::int8_t>;
// IEEE 754 binary16 bit patterns (colour look-up tables, format 2); see
// half_float.hpp for the conversion.
using HalfTable = Table<std::uint16_t>;

}  // namespace hf::io
