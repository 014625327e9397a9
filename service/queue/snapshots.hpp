#pragma once
// Which stored state shows a job's sample in 3D (the REST API's /api/jobs/{id}/snapshot and
// `vsl show ID --vtk DIR`): a running or stopped job's checkpoint (the sample as the test has
// deformed it so far), else the last snapshot the test stored (its end state once done), else
// the sample the job made (generation), else the sample its test started from (a test from
// before snapshots were stored): the source says which. A test's stored snapshots, in order,
// are the views of its slider and the files of its VTK series (job_snapshots).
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

/// One of a job's views in order: a stored snapshot of its test, or, for a job that stored none
/// (a generation, a test from before snapshots), the one state job_snapshot finds.
struct SnapshotEntry {
    std::optional<db::SnapshotInfo> stored; ///< unset: the fallback state
    std::string source;                     ///< for people: "snapshot at record 12 of job 7"
};

/// The job's views: its stored snapshots by record, else the one job_snapshot finds (none
/// when it finds none; `why` says why).
std::vector<SnapshotEntry> job_snapshots(db::Store& store, const db::JobRow& job, std::string& why);

/// View `index` of job_snapshots (which the caller has checked is in range) with each sphere's
/// displacement since the first view (jobs::displacement_since; zero for the first itself).
struct SnapshotView {
    JobSnapshot snap;
    std::vector<Vec3> displacement;
};
SnapshotView snapshot_view(db::Store& store, const db::JobRow& job,
                           const std::vector<SnapshotEntry>& entries, std::size_t index);

} // namespace vsl::service
