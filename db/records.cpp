#include "db/records.hpp"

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

std::string_view to_string(JobState state) {
    switch (state) {
    case JobState::queued:
        return "queued";
    case JobState::running:
        return "running";
    case JobState::done:
        return "done";
    case JobState::failed:
        return "failed";
    case JobState::cancelled:
        return "cancelled";
    }
    return "unknown"; // not an enumerator: the same fallback as every to_string of an enum
}

JobState job_state_from_string(std::string_view name) {
    for (JobState s : {JobState::queued, JobState::running, JobState::done, JobState::failed,
                       JobState::cancelled}) {
        if (to_string(s) == name) return s;
    }
    throw std::invalid_argument("unknown job state '" + std::string(name) + "'");
}

} // namespace vsl::db
