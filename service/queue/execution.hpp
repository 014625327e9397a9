#pragma once
// Running one claimed job against the store: the bridge between the jobs layer's hooks and the
// store. Used by the worker processes and by `vsl run`.
#include "db/store.hpp"
#include "jobs/job_types.hpp"
#include "jobs/spec.hpp"

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <string>

namespace vsl::service {

struct ExecuteOptions {
    /// Least time between two progress writes to the store (the last one is always written).
    std::chrono::milliseconds progress_interval{1000};
    /// Least time between two writes of a running job's series so far (only those that grew);
    /// its result replaces them when it ends.
    std::chrono::milliseconds series_interval{5000};
    /// Least time between two reads of the job's cancel flag.
    std::chrono::milliseconds cancel_poll_interval{200};
    /// Called on every progress report of the runner (e.g. a progress bar), unthrottled.
    std::function<void(const jobs::Progress&)> on_progress{};
    /// Set from outside to cancel the job (as DELETE /api/jobs/{id} does), e.g. on Ctrl-C.
    const std::atomic<bool>* cancel = nullptr;
    /// Set from outside to stop without a verdict: the job stays running for its worker's
    /// requeue and resumes from its last checkpoint.
    const std::atomic<bool>* stop = nullptr;
    /// How many threads the job may use now (jobs::JobHooks::threads); empty: its spec's.
    std::function<int()> threads{};
};

enum class Outcome {
    done,      ///< result stored
    failed,    ///< reason stored on the job
    cancelled, ///< stopped on request, state cancelled
    stopped,   ///< `stop` was set: the job is still running, to be requeued by the caller
    lost,      ///< the job was no longer ours when it ended (requeued or finished elsewhere)
    deferred,  ///< its result could not be stored (the disk is full): to be requeued by the
               ///< caller, its checkpoint kept, rather than failed
};

std::string_view to_string(Outcome o);

struct ExecuteResult {
    Outcome outcome = Outcome::done;
    std::string message; ///< the failure's reason
};

/// The store's record of job `id`'s output: what a local worker and the Slurm executor store.
db::JobResult job_result(const jobs::JobOutput& out, const jobs::JobSpec& spec, std::int64_t id);

/// Why a job whose stored spec does not parse fails: "<what> is not valid JSON: ..." or
/// "<what> is invalid: field: message; field: message".
std::string stored_spec_reason(const std::string& what, const jobs::StoredSpecError& e);

/// How many snapshots a test stores when its spec does not say: jobs::default_snapshots for a
/// lone test, none (the end state only) for a campaign's, whose hundreds would fill the store.
/// std::nullopt for a generation or a spec that says.
std::optional<int> defaulted_snapshots(const jobs::JobSpec& spec, const db::JobRow& job);

/// A test's snapshot into the store; a failed write is only logged: a view is lost, not the
/// test, whose result does not depend on it.
void store_snapshot(db::Store& store, std::int64_t id, const jobs::SnapshotOutput& s);

/// Runs `job` (already claimed: state running) to the end and records the outcome. Resumes from
/// the job's stored checkpoint when it has one. Never throws for a failure of the job itself.
ExecuteResult execute_job(db::Store& store, const db::JobRow& job,
                          const ExecuteOptions& options = {});

} // namespace vsl::service
