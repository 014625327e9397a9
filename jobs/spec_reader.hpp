#pragma once
// Reads a JSON job spec field by field, collecting every problem at once (unknown fields, wrong
// types, values out of range), each naming the field's path and the allowed range.
#include <nlohmann/json.hpp>

#include <optional>
#include <set>
#include <string>
#include <vector>

namespace vsl::jobs {

struct Problem {
    std::string field;   ///< JSON path, e.g. "sample.generate.spheres"
    std::string message; ///< what is wrong and what is allowed
};

class SpecReader {
  public:
    SpecReader(const nlohmann::json& j, std::string path, std::vector<Problem>& problems);

    /// A number in [lo, hi] (bounds inclusive unless open_lo/open_hi), default if absent.
    double number(const std::string& key, double def, double lo, double hi, bool open_lo = false,
                  bool open_hi = false);
    /// A required number.
    double required_number(const std::string& key, double lo, double hi, bool open_lo = false,
                           bool open_hi = false);
    long long integer(const std::string& key, long long def, long long lo, long long hi);
    long long required_integer(const std::string& key, long long lo, long long hi);
    bool boolean(const std::string& key, bool def);
    std::string choice(const std::string& key, const std::string& def,
                       const std::vector<std::string>& allowed);
    std::optional<std::string> optional_string(const std::string& key);
    bool has(const std::string& key) const;
    /// A sub-object reader (absent: an empty object).
    SpecReader object(const std::string& key);
    const nlohmann::json& raw(const std::string& key);
    void problem(const std::string& key, const std::string& message);
    /// Reports every field that no read asked for.
    void finish();
    const std::string& path() const { return path_; }
    std::string field(const std::string& key) const {
        return path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
    }

  private:
    const nlohmann::json* value(const std::string& key);
    nlohmann::json j_;
    std::string path_;
    std::vector<Problem>* problems_;
    std::set<std::string> seen_;
};

std::string range_text(double lo, double hi, bool open_lo, bool open_hi);

} // namespace vsl::jobs
