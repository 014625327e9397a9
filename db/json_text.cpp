#include "db/json_text.hpp"

#include <nlohmann/json.hpp>

#include <stdexcept>

namespace vsl::db {

namespace {
nlohmann::json parse(std::string_view text) {
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(std::string("invalid JSON: ") + e.what());
    }
}
} // namespace

std::string canonical_json(std::string_view text) {
    // nlohmann::json keeps objects in a std::map, so dump() sorts keys.
    const nlohmann::json j = parse(text);
    try {
        return j.dump();
    } catch (const nlohmann::json::exception& e) { // e.g. invalid UTF-8 in a string
        throw std::invalid_argument(std::string("invalid JSON: ") + e.what());
    }
}

std::string to_json_array(const std::vector<std::string>& strings) {
    return nlohmann::json(strings).dump();
}

std::vector<std::string> from_json_array(std::string_view text) {
    const nlohmann::json j = parse(text);
    if (!j.is_array()) throw std::invalid_argument("expected a JSON array of strings");
    std::vector<std::string> out;
    out.reserve(j.size());
    for (const auto& item : j) {
        if (!item.is_string()) throw std::invalid_argument("expected a JSON array of strings");
        out.push_back(item.get<std::string>());
    }
    return out;
}

} // namespace vsl::db
