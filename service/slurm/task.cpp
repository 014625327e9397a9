#include "service/slurm/task.hpp"

#include "jobs/pacer.hpp"
#include "jobs/runner.hpp"
#include "service/queue/execution.hpp"
#include "service/queue/worker.hpp"
#include "service/slurm/job_folder.hpp"

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace vsl::service {

namespace {

/// The folder's lock, held for the life of the task (released by the kernel if it is killed).
class FolderLock {
  public:
    explicit FolderLock(const std::filesystem::path& path)
        : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
        if (fd_ < 0)
            throw std::runtime_error("cannot open " + path.string() + ": " + std::strerror(errno));
        while (::flock(fd_, LOCK_EX) != 0) {
            if (errno != EINTR)
                throw std::runtime_error("cannot lock " + path.string() + ": " +
                                         std::strerror(errno));
        }
    }
    ~FolderLock() { ::close(fd_); }
    FolderLock(const FolderLock&) = delete;
    FolderLock& operator=(const FolderLock&) = delete;

  private:
    int fd_;
};

/// One line per start ("host:pid unix_ms fresh|resumed"): which process ran the job when, and
/// whether it went on from a checkpoint. The service reads it to tell a task that never started.
void record_start(const JobFolder& folder, bool resumed) {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                        std::chrono::system_clock::now().time_since_epoch())
                        .count();
    const std::string line =
        worker_name(::getpid()) + " " + std::to_string(ms) + (resumed ? " resumed\n" : " fresh\n");
    const int fd = ::open(folder.starts().c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0 || ::write(fd, line.data(), line.size()) != static_cast<ssize_t>(line.size()))
        spdlog::warn("task: cannot record its start in {}", folder.starts().string());
    if (fd >= 0) ::close(fd);
}

TaskResult write_failure(const JobFolder& folder, const std::string& reason) {
    write_file_atomic(folder.failure(), nlohmann::json{{"error", reason}}.dump());
    return {TaskOutcome::failed, reason};
}

} // namespace

TaskResult run_task(const std::filesystem::path& dir, const TaskOptions& options) {
    const JobFolder folder{dir};
    if (!std::filesystem::is_directory(dir))
        throw std::runtime_error("no job folder " + dir.string());
    FolderLock lock(folder.lock());
    if (std::filesystem::exists(folder.result())) return {TaskOutcome::done, {}};
    if (auto failure = read_file_if_exists(folder.failure()))
        return {TaskOutcome::failed, nlohmann::json::parse(*failure).value("error", "")};

    jobs::JobSpec spec;
    const auto text = read_file_if_exists(folder.spec());
    if (!text) return write_failure(folder, "the job folder has no spec.json");
    try {
        spec = jobs::parse_stored_spec(*text);
    } catch (const jobs::StoredSpecError& e) {
        return write_failure(folder, stored_spec_reason("spec.json", e));
    }
    const std::optional<std::string> resume = read_file_if_exists(folder.checkpoint());
    record_start(folder, resume.has_value());

    jobs::Pacer progress_writes(options.progress_interval);
    jobs::JobHooks hooks;
    hooks.progress = [&](const jobs::Progress& p) {
        if (!progress_writes.due()) return;
        try {
            write_file_atomic(folder.progress(), progress_text(p));
        } catch (const std::exception& e) {
            spdlog::warn("task: progress not written: {}", e.what()); // the next one will be
        }
    };
    jobs::Pacer series_writes(options.series_interval, false);
    hooks.series = [&](const std::vector<jobs::Series>& so_far) {
        if (!series_writes.due()) return;
        jobs::JobOutput partial;
        partial.series = so_far;
        try {
            write_file_atomic(folder.series(), encode_output(partial));
        } catch (const std::exception& e) {
            spdlog::warn("task: series so far not written: {}", e.what()); // the next one will be
        }
    };
    hooks.snapshot = [&](const jobs::SnapshotOutput& snap) {
        try {
            std::filesystem::create_directories(folder.snapshots());
            write_file_atomic(folder.snapshot(snap.record), encode_snapshot(snap));
        } catch (const std::exception& e) {
            spdlog::warn("task: snapshot at record {} not written: {}", snap.record, e.what());
        }
    };
    hooks.cancelled = [&] { return options.stop && options.stop->load(); };
    hooks.checkpoint = [&](const std::string& bytes) {
        try {
            write_file_atomic(folder.checkpoint(), bytes);
        } catch (const std::exception& e) {
            spdlog::warn("task: checkpoint not saved: {}", e.what()); // the last one stays
        }
    };
    hooks.load_sample = [&](std::int64_t sample_id) {
        const auto bytes = read_file_if_exists(folder.sample(sample_id));
        if (!bytes) throw std::out_of_range("no sample " + std::to_string(sample_id));
        return decode_sample(*bytes);
    };
    hooks.load_job_sample = [&](std::int64_t job_id) {
        const auto bytes = read_file_if_exists(folder.job_sample(job_id));
        if (!bytes) throw std::out_of_range("job " + std::to_string(job_id) + " made none");
        return decode_sample(*bytes);
    };

    if (resume) spdlog::info("task {}: resuming from its checkpoint", dir.string());
    try {
        const jobs::JobOutput out = jobs::run_job(spec, hooks, resume ? &*resume : nullptr);
        write_file_atomic(folder.result(), encode_output(out));
        return {TaskOutcome::done, {}};
    } catch (const jobs::Cancelled&) {
        return {TaskOutcome::stopped, {}};
    } catch (const jobs::JobError& e) {
        return write_failure(folder, e.what());
    } catch (const std::exception& e) {
        return write_failure(folder, std::string("internal error: ") + e.what());
    }
}

} // namespace vsl::service
