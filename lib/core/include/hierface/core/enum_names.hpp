// The names of an enum's values, written once per enum as a table, for the
// settings users type (--cmn running, method=mlp, "interpolation": "smooth")
// and the names files and messages print. One table replaces a switch for
// printing plus an if-chain for parsing that had to be kept in step.
//
// Thread safety: pure functions over constant tables.
#pragma once

#include "hierface/core/error.hpp"

#include <cstddef>
#include <string>

namespace hf {

template <class E>
struct EnumName {
    E value;
    const char* name;
};

// "a, b or c": the names of `table` in order, for messages.
template <class E, std::size_t N>
std::string enumChoices(const EnumName<E> (&table)[N])
{
    std::string out;
    for (std::size_t i = 0; i < N; ++i) {
        if (i) out += i + 1 == N ? " or " : ", ";
        out += table[i].name;
    }
    return out;
}

// The name of `value`; the first entry's name for a value the table lacks
// (only a cast can make one).
template <class E, std::size_t N>
const char* enumName(const EnumName<E> (&table)[N], E value)
{
    for (const auto& e : table)
        if (e.value == value) return e.name;
    return table[0].name;
}

// The value named `name`; false when there is none.
template <class E, std::size_t N>
bool tryParseEnum(const EnumName<E> (&table)[N], const std::string& name, E& out)
{
    for (const auto& e : table)
        if (name == e.name) {
            out = e.value;
            return true;
        }
    return false;
}

// The value named `name`. Throws hf::InvalidArgument
// "Unknown <what> '<name>' (use a, b or c)." otherwise.
template <class E, std::size_t N>
E parseEnum(const EnumName<E> (&table)[N], const std::string& name, const std::string& what)
{
    E out{};
    if (!tryParseEnum(table, name, out))
        throw InvalidArgument("Unknown " + what + " '" + name + "' (use " + enumChoices(table) + ").");
    return out;
}

}  // namespace hf
