#pragma once
// One way to name an enum's values: a table in declaration order, read by enum_name, so that
// every enum's to_string gives "unknown" for a value that is none of its enumerators. Header
// only, below every layer.
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace vsl {

/// The name of e in a table of the enum's names in declaration order (enumerators 0, 1, ...).
template <class E, std::size_t N>
constexpr std::string_view enum_name(E e, const std::array<std::string_view, N>& names) {
    const auto i = static_cast<std::size_t>(e);
    return i < N ? names[i] : std::string_view("unknown");
}

/// The value whose name is `name`, if any.
template <class E, std::size_t N>
constexpr std::optional<E> enum_from_name(std::string_view name,
                                          const std::array<std::string_view, N>& names) {
    for (std::size_t i = 0; i < N; ++i)
        if (names[i] == name) return static_cast<E>(i);
    return std::nullopt;
}

} // namespace vsl
