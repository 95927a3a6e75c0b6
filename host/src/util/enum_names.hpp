// Enum <-> text from one table per enum: the name of a value and the value of a name
// are both read from the same list, so the two directions cannot disagree.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace rcal {

template <class E>
struct EnumName {
    E value;
    const char* name;
};

/// The name of v in table; `unknown` for a value the table lacks.
template <class E, std::size_t N>
const char* enum_name(const EnumName<E> (&table)[N], const E v, const char* unknown = "?")
{
    for (const EnumName<E>& e : table) {
        if (e.value == v) {
            return e.name;
        }
    }
    return unknown;
}

/// The value named text in table, if any.
template <class E, std::size_t N>
std::optional<E> enum_value(const EnumName<E> (&table)[N], const std::string& text)
{
    for (const EnumName<E>& e : table) {
        if (text == e.name) {
            return e.value;
        }
    }
    return std::nullopt;
}

/// The names for a message: "a, b or c".
template <class E, std::size_t N>
std::string enum_choices(const EnumName<E> (&table)[N])
{
    std::string s;
    for (std::size_t i = 0; i < N; ++i) {
        s += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(table[i].name);
    }
    return s;
}

}  // namespace rcal
