#pragma once
// Checking a job spec before it is queued: the jobs layer's validation plus what only the store
// can tell (does the named sample exist, the campaign). Shared by POST /api/jobs and `vsl run`.
#include "db/store.hpp"
#include "jobs/spec.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vsl::service {

struct Submission {
    jobs::JobSpec spec;
    nlohmann::json canonical;   ///< canonical_spec(spec): what is stored and what runs
    std::string canonical_text; ///< canonical dumped (the stored text), made with it
    std::optional<std::int64_t> campaign_id;
    std::string executor = "local";         ///< "local" or "slurm" (see slurm_executor.hpp)
    std::optional<std::int64_t> depends_on; ///< the job making the sample of {"job": N}
};

/// Every problem at once (empty: `Submission` is valid): parse_submission, then check_stored.
Submission check_submission(db::Store& store, const nlohmann::json& spec,
                            std::vector<jobs::Problem>& problems);

/// The part of the check that needs no store: the spec parsed and, when it has no problem, made
/// canonical. The service runs it on the request's thread, beside the other requests, and only
/// check_stored and the insert one write at a time.
Submission parse_submission(const nlohmann::json& spec, std::vector<jobs::Problem>& problems);

/// What only the store can tell: the sample and the campaign the spec names exist, and the job
/// that makes its sample can still make one (then `s` waits for it).
void check_stored(db::Store& store, const nlohmann::json& spec, Submission& s,
                  std::vector<jobs::Problem>& problems);

/// Queues a checked submission; returns the job id.
std::int64_t queue_job(db::Store& store, const Submission& s, std::int64_t priority = 0);

/// Takes one queued job by id for `worker` (queued -> running, attempts + 1). False when the job
/// is not queued. The store's claim_next_job takes the queue's head; `vsl run` needs its own job.
bool claim_job(db::Store& store, std::int64_t id, const std::string& worker);

} // namespace vsl::service
