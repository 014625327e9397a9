#pragma once
// Which stored state shows a job's sample in 3D (the REST API's /api/jobs/{id}/snapshot and
// `vsl show ID --vtk DIR`): a running or stopped job's checkpoint (the sample as the test has
// deformed it so far), else the sample the job made (generation), else the sample its test
// started from. Checkpoints go when a job ends (db/migrations.cpp), so a finished test shows its
// initial sample: the source says which.
#include "db/store.hpp"
#include "jobs/snapshot.hpp"

#include <optional>
#include <string>

namespace vsl::service {

struct JobSnapshot {
    jobs::SampleSnapshot snapshot;
    std::string source; ///< for people: "checkpoint of job 7", "sample 3 (made by job 2)"
};

/// The snapshot of the job `job`; nullopt with `why` set when it has no stored state yet.
/// Throws std::runtime_error when the stored bytes cannot be read by this build.
std::optional<JobSnapshot> job_snapshot(db::Store& store, const db::JobRow& job, std::string& why);

} // namespace vsl::service
