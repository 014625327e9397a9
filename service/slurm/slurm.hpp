#pragma once
// Slurm's vocabulary for the Slurm executor: the command lines it runs (sbatch, squeue,
// scontrol, scancel, sacct), parsers of their answers, and what each Slurm job state means for
// one of our jobs. Pure functions: tested without Slurm.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vsl::service {

/// What every task of the executor's job arrays asks of the cluster.
struct SlurmSettings {
    std::string partition{};  ///< --partition; empty: the cluster's default
    std::string account{};    ///< --account; empty: the user's default
    std::string time_limit{}; ///< --time, Slurm's format ("4:00:00", "2-00:00:00"); empty: default
    int cpus_per_task = 1;    ///< --cpus-per-task
    std::vector<std::string> extra_args{}; ///< more sbatch options, passed as given
    std::string job_name{};                ///< names every array of this service (squeue --name)
};

/// One task of a job array as squeue lists it.
struct SlurmTask {
    std::string id;     ///< "<array job id>_<task id>"
    std::string state;  ///< PENDING, RUNNING, COMPLETED, FAILED, ...
    std::string reason; ///< why it waits or why it ended ("Priority", "NonZeroExitCode", ...)
    std::string node;   ///< where it runs or ran; empty while pending
};

/// What a Slurm state means for our job.
enum class TaskPhase {
    waiting,   ///< not running now (pending, requeued, held): our job is queued
    running,   ///< our job is running
    completed, ///< the task ended by itself: its folder holds the verdict
    transient, ///< ended by something outside the job (node failure, kill): worth a retry
    fatal,     ///< ended by a limit the job will hit again (time, memory): the job fails
    cancelled, ///< scancel
};

/// The phase of a state name (sacct's "CANCELLED by 0" reads as CANCELLED). Unknown names are
/// transient: a retry is the safe guess.
TaskPhase task_phase(std::string_view state);

/// sbatch for an array of `tasks` tasks of `script`, printing only the array's job id.
std::vector<std::string> sbatch_command(const SlurmSettings& s, const std::filesystem::path& script,
                                        std::size_t tasks, const std::filesystem::path& log_dir,
                                        const std::filesystem::path& work_dir);
/// The array job id from `sbatch --parsable`'s answer ("4711" or "4711;cluster").
std::optional<std::string> parse_sbatch_job_id(const std::string& out);

/// squeue of every task of the arrays named `job_name`, finished ones included (as long as the
/// controller remembers them: MinJobAge), one task per line.
std::vector<std::string> squeue_command(const std::string& job_name);
std::vector<SlurmTask> parse_squeue(const std::string& out);

/// scontrol's one-line record of a job ("-o"): its Key=Value fields.
std::vector<std::string> scontrol_show_command(const std::string& task_id);
std::map<std::string, std::string> parse_scontrol_record(const std::string& out);

/// sacct (when the cluster keeps accounting) for a task squeue no longer knows.
std::vector<std::string> sacct_command(const std::string& task_id);
/// State and exit code of the task's allocation from sacct's parsable answer.
std::optional<std::pair<std::string, std::string>> parse_sacct(const std::string& out,
                                                               const std::string& task_id);

std::vector<std::string> scancel_command(const std::string& task_id);

/// `text` quoted for sh.
std::string shell_quote(const std::string& text);
/// The batch script of a job array: task i runs `vsl task` on line i + 1 of `list`.
std::string batch_script(const std::filesystem::path& vsl, const std::filesystem::path& list);

} // namespace vsl::service
