#pragma once
// JSON text helpers: the store keeps JSON columns as canonical text.

#include <string>
#include <string_view>
#include <vector>

namespace vsl::db {

/// Parses `text` and writes it back compactly with object keys sorted, so equal documents get
/// equal text. Throws std::invalid_argument when `text` is not JSON.
std::string canonical_json(std::string_view text);

/// ["a","b"] <-> {"a", "b"}; the parse throws std::invalid_argument unless given an array of
/// strings.
std::string to_json_array(const std::vector<std::string>& strings);
std::vector<std::string> from_json_array(std::string_view text);

} // namespace vsl::db
