#pragma once
// The resumable state of a running job: the engine scene, the protocol's phase and named
// variables, the series recorded so far and the summary. A job advances chunk by chunk; between
// chunks the whole state can be saved, and a restored job continues bit-identically.
#include "engine/scene.hpp"
#include "jobs/job_types.hpp"

#include <map>
#include <memory>
#include <string>

namespace vsl::jobs {

struct JobState {
    int phase = 0;
    std::map<std::string, double> v; ///< protocol variables (never NaN-sensitive: saved bitwise)
    std::vector<Series> series;
    nlohmann::json summary = nlohmann::json::object();
    std::unique_ptr<Scene> scene;
    std::optional<SampleOutput> sample;

    double get(const std::string& k, double def = 0) const {
        auto it = v.find(k);
        return it == v.end() ? def : it->second;
    }
    Series& table(const std::string& name);
};

std::string save_job_state(const JobState& s);
JobState load_job_state(const std::string& bytes);

} // namespace vsl::jobs
