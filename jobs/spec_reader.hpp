#pragma once
// Reads a JSON job spec field by field, collecting every problem at once (unknown fields, wrong
// types, values out of range), each naming the field's path and the allowed range. The reads are
// the spec's one table of fields: a reader given a schema (describe_into) also writes each field
// it reads, with its type, range and default, as JSON Schema (the OpenAPI document's, so that
// the documented and the validated fields cannot drift; jobs/spec_schema.cpp).
#include <nlohmann/json.hpp>

#include <cstdint>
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
    /// A string of at most max_bytes (longer: a problem, std::nullopt).
    std::optional<std::string> optional_string(const std::string& key,
                                               std::size_t max_bytes = SIZE_MAX);
    bool has(const std::string& key) const;
    /// A sub-object reader (absent: an empty object).
    SpecReader object(const std::string& key);
    /// The objects of an array (absent: none), each with its own reader at "key[k]" whose reads
    /// describe the items' schema (one for all); not an array or over max_items: a problem.
    std::vector<SpecReader> objects(const std::string& key, std::size_t max_items,
                                    const std::string& description);
    /// The value as it is, for the caller to check; `schema` documents what it accepts.
    const nlohmann::json& raw(const std::string& key,
                              const nlohmann::json& schema = nlohmann::json::object());
    /// Records every field read from now on into `schema` (an object schema, filled in).
    void describe_into(nlohmann::json& schema);
    /// Records `field` (merged with what other reads of it recorded) when describing; first
    /// come, first kept: a rule the plain reads cannot say is described before they read.
    void describe(const std::string& key, nlohmann::json field, bool required = false);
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
    nlohmann::json* schema_ = nullptr;
};

std::string range_text(double lo, double hi, bool open_lo, bool open_hi);

} // namespace vsl::jobs
