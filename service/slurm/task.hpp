#pragma once
// `vsl task DIR`: one job run from its job folder (job_folder.hpp), as a task of a Slurm job
// array runs it on a compute node. It resumes from the folder's checkpoint when there is one,
// saves a checkpoint there every numerics.checkpoint_every_s, and leaves its verdict in the
// folder; it never opens the database. Two tasks of one folder (a requeued task beside a stray
// one) take turns on the folder's lock, and a task whose folder holds a verdict ends at once.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>

namespace vsl::service {

enum class TaskOutcome {
    done,    ///< result.bin written (or there already)
    failed,  ///< failure.json written: the job itself failed
    stopped, ///< `stop` was set: no verdict; the next task resumes from the checkpoint
};

struct TaskOptions {
    /// Least time between two writes of progress.json.
    std::chrono::milliseconds progress_interval{1000};
    /// Least time between two writes of series.bin (the series so far, for the service to show).
    std::chrono::milliseconds series_interval{5000};
    /// Set from outside (SIGTERM from scancel or pre-emption) to stop without a verdict.
    const std::atomic<bool>* stop = nullptr;
};

struct TaskResult {
    TaskOutcome outcome = TaskOutcome::done;
    std::string message; ///< the failure's reason
};

/// Never throws for a failure of the job: that is written to failure.json. Throws
/// std::runtime_error when the folder itself cannot be used (nothing to write a verdict into).
TaskResult run_task(const std::filesystem::path& dir, const TaskOptions& options = {});

} // namespace vsl::service
