#include "jobs/json_text.hpp"

#include <string>

namespace vsl::jobs {

std::size_t json_nesting_depth(std::string_view text) {
    std::size_t depth = 0, deepest = 0;
    bool in_string = false, escaped = false;
    for (const char c : text) {
        if (in_string) {
            if (escaped)
                escaped = false;
            else if (c == '\\')
                escaped = true;
            else if (c == '"')
                in_string = false;
            continue;
        }
        if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            deepest = std::max(deepest, ++depth);
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth; // unbalanced closers are the parser's to report
        }
    }
    return deepest;
}

nlohmann::json parse_json_text(std::string_view text, std::size_t max_depth) {
    if (const std::size_t depth = json_nesting_depth(text); depth > max_depth)
        throw JsonTextError("nested " + std::to_string(depth) + " levels deep; at most " +
                            std::to_string(max_depth) + " are accepted");
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        // parse_error, and out_of_range 406 for a number past double's range
        throw JsonTextError(e.what());
    }
}

} // namespace vsl::jobs
