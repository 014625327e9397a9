#include "jobs/spec_reader.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <sstream>

namespace vsl::jobs {

std::string range_text(double lo, double hi, bool open_lo, bool open_hi) {
    std::ostringstream s;
    s << (open_lo ? "(" : "[") << lo << ", " << hi << (open_hi ? ")" : "]");
    return s.str();
}

SpecReader::SpecReader(const nlohmann::json& j, std::string path, std::vector<Problem>& problems)
    : j_(j), path_(std::move(path)), problems_(&problems) {
    if (!j_.is_object()) {
        if (!j_.is_null())
            problems_->push_back({path_.empty() ? "(spec)" : path_, "must be an object"});
        j_ = nlohmann::json::object();
    }
}

void SpecReader::problem(const std::string& key, const std::string& message) {
    problems_->push_back({field(key), message});
}

bool SpecReader::has(const std::string& key) const {
    return j_.contains(key);
}

const nlohmann::json* SpecReader::value(const std::string& key) {
    seen_.insert(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
}

void SpecReader::describe_into(nlohmann::json& schema) {
    schema_ = &schema;
    if (!schema_->contains("type")) {
        (*schema_)["type"] = "object";
        (*schema_)["properties"] = nlohmann::json::object();
        (*schema_)["additionalProperties"] = false; // finish() refuses unknown fields
    }
}

void SpecReader::describe(const std::string& key, nlohmann::json field, bool required) {
    if (!schema_) return;
    auto& props = (*schema_)["properties"];
    if (!props.contains(key)) props[key] = std::move(field);
    if (required) {
        auto& list = (*schema_)["required"];
        if (std::find(list.begin(), list.end(), key) == list.end()) list.push_back(key);
    }
}

namespace {

/// A number's bounds as OpenAPI 3.0 (JSON Schema draft 4) writes them.
nlohmann::json number_schema(const char* type, double lo, double hi, bool open_lo, bool open_hi) {
    nlohmann::json f = {{"type", type}, {"minimum", lo}, {"maximum", hi}};
    if (open_lo) f["exclusiveMinimum"] = true;
    if (open_hi) f["exclusiveMaximum"] = true;
    return f;
}

} // namespace

const nlohmann::json& SpecReader::raw(const std::string& key, const nlohmann::json& schema) {
    describe(key, schema);
    static const nlohmann::json null;
    const auto* v = value(key);
    return v ? *v : null;
}

double SpecReader::number(const std::string& key, double def, double lo, double hi, bool open_lo,
                          bool open_hi) {
    if (schema_) {
        auto f = number_schema("number", lo, hi, open_lo, open_hi);
        if (std::isfinite(def) && def >= lo && def <= hi) f["default"] = def;
        describe(key, std::move(f));
    }
    const auto* v = value(key);
    if (!v) return def;
    if (!v->is_number()) {
        problem(key, "must be a number in " + range_text(lo, hi, open_lo, open_hi));
        return def;
    }
    const double x = v->get<double>();
    if (std::fpclassify(x) == FP_SUBNORMAL) {
        problem(key, "must be in " + range_text(lo, hi, open_lo, open_hi) + ", got " + v->dump() +
                         " (subnormal: below any physical value)");
        return def;
    }
    const bool ok =
        std::isfinite(x) && (open_lo ? x > lo : x >= lo) && (open_hi ? x < hi : x <= hi);
    if (!ok) {
        std::ostringstream s;
        s << "must be in " << range_text(lo, hi, open_lo, open_hi) << ", got " << x;
        problem(key, s.str());
        return def;
    }
    return x;
}

double SpecReader::required_number(const std::string& key, double lo, double hi, bool open_lo,
                                   bool open_hi) {
    describe(key, number_schema("number", lo, hi, open_lo, open_hi), true);
    if (!has(key)) {
        seen_.insert(key);
        problem(key, "is required: a number in " + range_text(lo, hi, open_lo, open_hi));
        return std::nan("");
    }
    return number(key, std::nan(""), lo, hi, open_lo, open_hi);
}

long long SpecReader::integer(const std::string& key, long long def, long long lo, long long hi) {
    if (schema_) {
        auto f = number_schema("integer", 0, 0, false, false);
        f["minimum"] = lo;
        f["maximum"] = hi;
        if (def >= lo && def <= hi) f["default"] = def;
        describe(key, std::move(f));
    }
    const auto* v = value(key);
    if (!v) return def;
    if (!v->is_number_integer()) {
        problem(key,
                "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return def;
    }
    // 2^63 and above parse as unsigned, which get<long long> would wrap to a negative number:
    // the message quotes the number as given.
    const bool past = v->is_number_unsigned() && v->get<unsigned long long>() > LLONG_MAX;
    const long long x = past ? LLONG_MAX : v->get<long long>();
    if (past || x < lo || x > hi) {
        problem(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                         v->dump());
        return def;
    }
    return x;
}

long long SpecReader::required_integer(const std::string& key, long long lo, long long hi) {
    describe(key, {{"type", "integer"}, {"minimum", lo}, {"maximum", hi}}, true);
    if (!has(key)) {
        seen_.insert(key);
        problem(key, "is required: an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
        return lo;
    }
    return integer(key, lo, lo, hi);
}

bool SpecReader::boolean(const std::string& key, bool def) {
    describe(key, {{"type", "boolean"}, {"default", def}});
    const auto* v = value(key);
    if (!v) return def;
    if (!v->is_boolean()) {
        problem(key, "must be true or false");
        return def;
    }
    return v->get<bool>();
}

std::string SpecReader::choice(const std::string& key, const std::string& def,
                               const std::vector<std::string>& allowed) {
    if (schema_) {
        nlohmann::json f = {{"type", "string"}, {"enum", allowed}};
        if (!def.empty()) f["default"] = def;
        describe(key, std::move(f));
    }
    const auto* v = value(key);
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    if (!v) return def;
    if (!v->is_string()) {
        problem(key, "must be one of: " + list);
        return def;
    }
    const auto s = v->get<std::string>();
    for (const auto& a : allowed)
        if (a == s) return s;
    problem(key, "unknown value '" + s + "'; allowed: " + list);
    return def;
}

std::optional<std::string> SpecReader::optional_string(const std::string& key,
                                                       std::size_t max_bytes) {
    if (schema_) {
        nlohmann::json f = {{"type", "string"}};
        if (max_bytes != SIZE_MAX) f["maxLength"] = max_bytes; // bytes bound characters too
        describe(key, std::move(f));
    }
    const auto* v = value(key);
    if (!v) return std::nullopt;
    if (!v->is_string()) {
        problem(key, "must be a string");
        return std::nullopt;
    }
    const auto& s = v->get_ref<const std::string&>();
    if (s.size() > max_bytes) {
        problem(key,
                "has " + std::to_string(s.size()) + " bytes; at most " + std::to_string(max_bytes));
        return std::nullopt;
    }
    return s;
}

SpecReader SpecReader::object(const std::string& key) {
    const auto* v = value(key);
    // null is not "absent": {"generate": null} asked for something, and defaults would hide it
    if (v && v->is_null()) problem(key, "must be an object, not null");
    SpecReader sub(v && !v->is_null() ? *v : nlohmann::json::object(), field(key), *problems_);
    if (schema_) {
        auto& props = (*schema_)["properties"];
        if (!props.contains(key)) props[key] = nlohmann::json::object();
        sub.describe_into(props[key]);
    }
    return sub;
}

std::vector<SpecReader> SpecReader::objects(const std::string& key, std::size_t max_items,
                                            const std::string& description) {
    describe(key, {{"type", "array"},
                   {"minItems", 1},
                   {"maxItems", max_items},
                   {"description", description},
                   {"items", nlohmann::json::object()}});
    std::vector<SpecReader> items;
    const auto* v = value(key);
    if (!v) return items;
    if (!v->is_array() || v->empty() || v->size() > max_items) {
        problem(key, "must be a list of 1 to " + std::to_string(max_items) + " objects");
        return items;
    }
    for (std::size_t k = 0; k < v->size(); ++k) {
        items.emplace_back((*v)[k], field(key) + "[" + std::to_string(k) + "]", *problems_);
        if (schema_) items.back().describe_into((*schema_)["properties"][key]["items"]);
    }
    return items;
}

void SpecReader::finish() {
    for (auto it = j_.begin(); it != j_.end(); ++it)
        if (!seen_.count(it.key())) problem(it.key(), "unknown field");
}

} // namespace vsl::jobs
