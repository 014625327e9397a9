#include "jobs/spec_reader.hpp"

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

const nlohmann::json& SpecReader::raw(const std::string& key) {
    static const nlohmann::json null;
    const auto* v = value(key);
    return v ? *v : null;
}

double SpecReader::number(const std::string& key, double def, double lo, double hi, bool open_lo,
                          bool open_hi) {
    const auto* v = value(key);
    if (!v) return def;
    if (!v->is_number()) {
        problem(key, "must be a number in " + range_text(lo, hi, open_lo, open_hi));
        return def;
    }
    const double x = v->get<double>();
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
    if (!has(key)) {
        seen_.insert(key);
        problem(key, "is required: a number in " + range_text(lo, hi, open_lo, open_hi));
        return std::nan("");
    }
    return number(key, std::nan(""), lo, hi, open_lo, open_hi);
}

long long SpecReader::integer(const std::string& key, long long def, long long lo, long long hi) {
    const auto* v = value(key);
    if (!v) return def;
    if (!v->is_number_integer()) {
        problem(key,
                "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return def;
    }
    const long long x = v->get<long long>();
    if (x < lo || x > hi) {
        problem(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                         std::to_string(x));
        return def;
    }
    return x;
}

long long SpecReader::required_integer(const std::string& key, long long lo, long long hi) {
    if (!has(key)) {
        seen_.insert(key);
        problem(key, "is required: an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
        return lo;
    }
    return integer(key, lo, lo, hi);
}

bool SpecReader::boolean(const std::string& key, bool def) {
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

std::optional<std::string> SpecReader::optional_string(const std::string& key) {
    const auto* v = value(key);
    if (!v) return std::nullopt;
    if (!v->is_string()) {
        problem(key, "must be a string");
        return std::nullopt;
    }
    return v->get<std::string>();
}

SpecReader SpecReader::object(const std::string& key) {
    const auto* v = value(key);
    return SpecReader(v ? *v : nlohmann::json::object(), field(key), *problems_);
}

void SpecReader::finish() {
    for (auto it = j_.begin(); it != j_.end(); ++it)
        if (!seen_.count(it.key())) problem(it.key(), "unknown field");
}

} // namespace vsl::jobs
