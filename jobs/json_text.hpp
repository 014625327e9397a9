#pragma once
// The one reader of JSON text from outside (request bodies, spec files, stored specs): nesting
// is checked before nlohmann parses, because its parser and every copy of the value (the spec
// reader's) recurse once per level, and 100 000 levels overflow the stack of a request thread.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <stdexcept>
#include <string_view>

namespace vsl::jobs {

/// Deepest nesting of arrays and objects accepted; a spec needs 5 (a campaign's sweep 6).
inline constexpr std::size_t max_json_depth = 64;

/// Why a text gives no JSON value: malformed, nested deeper than max_json_depth, or a number
/// out of double's range (1e400).
class JsonTextError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// The value of `text`; JsonTextError naming the reason when there is none. Linear in the
/// text's size, no recursion deeper than max_json_depth.
nlohmann::json parse_json_text(std::string_view text, std::size_t max_depth = max_json_depth);

/// The deepest nesting of '[' and '{' outside strings (a scan, no parse).
std::size_t json_nesting_depth(std::string_view text);

} // namespace vsl::jobs
