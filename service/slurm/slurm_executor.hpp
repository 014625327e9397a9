#pragma once
// The Slurm executor: runs the jobs whose executor is "slurm" as tasks of Slurm job arrays, one
// thread of the service. Each round it
//   1. submits the queued jobs not yet in Slurm as one array (sbatch), each task running
//      `vsl task` on the job's folder under the shared root (job_folder.hpp);
//   2. reads every task of its arrays (squeue) and maps Slurm's states onto the jobs':
//      pending -> queued, running -> running with the folder's progress, and a task's end ->
//      the folder's verdict (ingested in one transaction), or Slurm's reason on the job;
//   3. scancels the tasks of cancelled jobs, and tasks that no job owns any more.
// A task that ends without a verdict (killed, node failure, no result) is submitted again, up
// to max_attempts, and resumes from the folder's last checkpoint; time and memory limits fail
// the job at once with Slurm's reason. The service alone writes the database; the tasks write
// only their folders. Everything it needs survives a restart of the service: the database
// holds each job's task id, the folders hold the rest.
#include "service/slurm/command.hpp"
#include "service/slurm/slurm.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace vsl::service {

struct SlurmExecutorOptions {
    std::string db_path = "vsl.db";
    /// The folder the service and the nodes share: job-<id>/ per job, batches/, logs/.
    std::filesystem::path root{};
    SlurmSettings slurm{}; ///< job_name empty: default_job_name(root)
    /// The `vsl` binary as the nodes see it; empty: this process's own.
    std::string vsl_binary{};
    std::chrono::milliseconds poll_interval{1000};
    /// How long a task that ended without a verdict is watched before it is judged: a file
    /// still arriving on a network filesystem, or a requeue (scontrol requeue) after a kill.
    std::chrono::milliseconds settle{10000};
    std::int64_t max_attempts = 3; ///< submissions after which a job without a verdict fails
    std::size_t max_array = 1000;  ///< tasks per sbatch (clusters cap MaxArraySize)
    CommandRunner run = run_command;
};

/// "vsl-" and a hash of the root: services with different roots do not touch each other's
/// tasks.
std::string default_job_name(const std::filesystem::path& root);

class SlurmExecutor {
  public:
    explicit SlurmExecutor(SlurmExecutorOptions options);
    ~SlurmExecutor(); ///< stop()
    SlurmExecutor(const SlurmExecutor&) = delete;
    SlurmExecutor& operator=(const SlurmExecutor&) = delete;

    /// Rounds every poll_interval on a thread of its own.
    void start();
    /// Leaves the tasks running: a later start follows them again.
    void stop();
    /// One round on the calling thread (tests drive it so, without start()).
    void poll_once();
    /// {"root", "job_name", "polls", "last_error"} for /api/health.
    nlohmann::json status() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace vsl::service
