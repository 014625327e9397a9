#include "db/records.hpp"

#include "common/enum_names.hpp"

#include <set>
#include <stdexcept>
#include <string>

namespace vsl::db {

std::size_t check_columns(const std::vector<std::string>& names, const Columns& data) {
    if (names.size() != data.size()) {
        throw std::invalid_argument("got " + std::to_string(names.size()) + " column names for " +
                                    std::to_string(data.size()) + " columns");
    }
    if (names.empty()) throw std::invalid_argument("no columns");
    const std::set<std::string> distinct(names.begin(), names.end());
    if (distinct.size() != names.size() || distinct.count("") != 0) {
        throw std::invalid_argument("column names must be non-empty and distinct");
    }
    for (const auto& column : data) {
        if (column.size() != data.front().size()) {
            throw std::invalid_argument("columns differ in length");
        }
    }
    return data.front().size();
}

namespace {
constexpr std::array<std::string_view, 5> job_state_names{"queued", "running", "done", "failed",
                                                          "cancelled"};
}

std::string_view to_string(JobState state) {
    return enum_name(state, job_state_names);
}

JobState job_state_from_string(std::string_view name) {
    if (const auto s = enum_from_name<JobState>(name, job_state_names)) return *s;
    throw std::invalid_argument("unknown job state '" + std::string(name) + "'");
}

} // namespace vsl::db
