#pragma once
// What a running job exchanges with whoever runs it (CLI, worker process, Slurm task): hooks for
// progress, cancellation, checkpoints and sample look-up, and the output it produces.
#include "jobs/series.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vsl::jobs {

struct Progress {
    double fraction = 0; ///< 0..1
    double eta_s = -1;   ///< estimated seconds left, -1 when unknown
    std::string stage;
};

/// A snapshot of a test's sample (jobs/snapshot.hpp's encode_snapshot), at a row of its main
/// series: the test gives the same row the same snapshot in every run and every resume, so a
/// store keyed by (job, record) neither loses nor doubles one when a job resumes.
struct SnapshotOutput {
    std::int64_t record = 0; ///< row of the main series it was taken at
    double axial_strain = 0; ///< eps1 of that row
    double time_s = 0;       ///< s since the loading started
    bool end = false;        ///< the test's last state
    std::string bytes;
};

struct JobHooks {
    std::function<void(const Progress&)> progress;
    std::function<bool()> cancelled;
    /// Receives a job checkpoint (opaque bytes) every Numerics::checkpoint_every_s, and once more
    /// when `cancelled` stops the job.
    std::function<void(const std::string&)> checkpoint;
    /// Receives the series recorded so far, five times a second while the job runs, so that a
    /// running job's curves can be watched (the hook decides what to keep).
    std::function<void(const std::vector<Series>&)> series;
    /// Receives each snapshot of a test's sample as it is taken (TestSpec::snapshots), the end
    /// one included; a test resumed from a checkpoint takes again those after it.
    std::function<void(const SnapshotOutput&)> snapshot;
    /// Returns a stored sample; throws std::out_of_range if unknown.
    std::function<struct SampleOutput(std::int64_t)> load_sample;
    /// Returns the sample made by the job with this id; throws std::out_of_range if none.
    std::function<struct SampleOutput(std::int64_t)> load_job_sample;
    /// How many threads the job may use now, asked every few seconds (0 or absent: its
    /// numerics.threads; never fewer): a job alone on a machine takes the idle cores and gives
    /// them back when others start. No result depends on it.
    std::function<int()> threads;
};

/// A sample: an engine checkpoint of a consolidated packing plus what describes it.
struct SampleOutput {
    std::string state;   ///< engine checkpoint bytes
    nlohmann::json meta; ///< n0, e0, z0, zm0, p0_kPa, spheres, d50_mm, contact ...
};

struct JobOutput {
    nlohmann::json summary;
    std::vector<Series> series;
    std::optional<SampleOutput> sample;
};

/// A job stopped on purpose (cancel) — not a failure of the job.
struct Cancelled : std::runtime_error {
    Cancelled() : std::runtime_error("cancelled") {}
};

/// A job that cannot complete; the message says why and what to change.
struct JobError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

} // namespace vsl::jobs
