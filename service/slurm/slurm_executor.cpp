#include "service/slurm/slurm_executor.hpp"

#include "db/error.hpp"
#include "db/store.hpp"
#include "jobs/spec.hpp"
#include "service/queue/execution.hpp"
#include "service/queue/supervisor.hpp"
#include "service/slurm/job_folder.hpp"

#include <spdlog/spdlog.h>

#include <condition_variable>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace vsl::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

std::int64_t unix_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

std::string first_line(const std::string& s) {
    std::string line = s.substr(0, s.find('\n'));
    return line.size() > 300 ? line.substr(0, 300) + "..." : line;
}

/// How often `vsl task` started in this folder.
std::int64_t count_starts(const JobFolder& folder) {
    std::ifstream in(folder.starts());
    std::int64_t n = 0;
    std::string line;
    while (std::getline(in, line)) n += line.empty() ? 0 : 1;
    return n;
}

} // namespace

std::string default_job_name(const fs::path& root) {
    const std::size_t h = std::hash<std::string>{}(fs::absolute(root).lexically_normal().string());
    char buf[32];
    std::snprintf(buf, sizeof buf, "vsl-%08zx", h & 0xffffffffu);
    return buf;
}

struct SlurmExecutor::Impl {
    SlurmExecutorOptions o;
    std::optional<db::Store> store;
    /// Jobs whose task ended without a verdict, since when (see settle).
    std::map<std::int64_t, Clock::time_point> ended_since;
    /// Tasks asked to stop, when: scancel is repeated only now and then.
    std::map<std::string, Clock::time_point> scancelled;
    /// The progress text last copied into the store, per job.
    std::map<std::int64_t, std::string> progress_seen;
    /// The modification time of the series.bin last copied into the store, per job.
    std::map<std::int64_t, std::filesystem::file_time_type> series_seen;
    /// The snapshot files already stored, per job.
    std::map<std::int64_t, std::set<std::filesystem::path>> snapshots_seen;

    mutable std::mutex mutex;
    std::condition_variable wake;
    bool stopping = false;
    std::int64_t polls = 0;
    std::string last_error;
    std::thread thread;

    explicit Impl(SlurmExecutorOptions options) : o(std::move(options)) {
        if (o.root.empty()) throw std::invalid_argument("the Slurm executor needs a shared folder");
        o.root = fs::absolute(o.root).lexically_normal();
        if (o.slurm.job_name.empty()) o.slurm.job_name = default_job_name(o.root);
        if (o.vsl_binary.empty()) o.vsl_binary = self_executable();
        for (const char* sub : {"batches", "logs"}) fs::create_directories(o.root / sub);
    }

    db::Store& db() {
        if (!store) store.emplace(o.db_path);
        return *store;
    }

    void note_error(const std::string& e) {
        std::lock_guard lock(mutex);
        if (e != last_error) spdlog::warn("slurm executor: {}", e);
        last_error = e;
    }

    JobFolder folder_of(std::int64_t id) const { return JobFolder::of_job(o.root, id); }

    // ---- 1. submission --------------------------------------------------------------------

    /// The stored sample as a file of the folder, unless it is there already.
    std::string export_sample(const fs::path& path, std::optional<db::SampleRow> row,
                              const std::string& what) {
        if (fs::exists(path)) return {};
        if (!row) return "no sample " + what;
        jobs::SampleOutput s;
        s.state.assign(row->packing.begin(), row->packing.end());
        s.meta = json::parse(row->metadata_json);
        write_file_atomic(path, encode_sample(s));
        return {};
    }

    /// The spec the task runs: the stored one, with the snapshots a local worker would take
    /// when it does not say (defaulted_snapshots), so both executors store the same.
    static std::string task_spec(const db::JobRow& job, const jobs::JobSpec& spec) {
        const auto n = defaulted_snapshots(spec, job);
        if (!n) return job.spec_json;
        json j = json::parse(job.spec_json);
        j["snapshots"] = *n;
        return j.dump();
    }

    /// The job's folder with its spec (and the stored sample it starts from). A folder from an
    /// earlier attempt keeps its checkpoint. Returns the problem, empty when ready.
    std::string prepare_folder(const db::JobRow& job) {
        const JobFolder folder = folder_of(job.id);
        fs::create_directories(folder.dir);
        jobs::JobSpec spec;
        try {
            spec = jobs::parse_stored_spec(job.spec_json);
        } catch (const jobs::StoredSpecError& e) {
            write_file_atomic(folder.spec(), job.spec_json); // the task reports it too
            return stored_spec_reason("stored spec", e);
        }
        write_file_atomic(folder.spec(), task_spec(job, spec));
        if (!spec.test) return {};
        const std::int64_t id = spec.test->sample.id;
        if (spec.test->sample.source == jobs::SampleSource::id)
            return export_sample(folder.sample(id), db().get_sample(id),
                                 "with id " + std::to_string(id));
        if (spec.test->sample.source == jobs::SampleSource::job) {
            const auto made = db().samples_of_job(id);
            return export_sample(folder.job_sample(id),
                                 made.empty() ? std::nullopt : db().get_sample(made.front()),
                                 "made by job " + std::to_string(id));
        }
        return {};
    }

    /// False while the job it waits for (a campaign's generation) is not done.
    bool may_start(const db::JobRow& job) {
        if (!job.depends_on) return true;
        const auto dep = db().get_job(*job.depends_on);
        return !dep || dep->state == db::JobState::done;
    }

    void submit_queued() {
        db::JobFilter f;
        f.states = {db::JobState::queued};
        f.executor = "slurm";
        std::vector<db::JobRow> batch;
        for (db::JobRow& j : db().list_jobs(f)) {
            if (j.external_id || j.cancel_requested || !may_start(j)) continue;
            std::string problem;
            try {
                problem = prepare_folder(j);
            } catch (const std::exception& e) {
                note_error("job " + std::to_string(j.id) + ": " + e.what());
                continue; // the shared folder may come back
            }
            if (!problem.empty()) {
                db().fail_job(j.id, problem);
                continue;
            }
            batch.push_back(std::move(j));
            if (batch.size() >= o.max_array) break;
        }
        if (batch.empty()) return;

        const std::string stem = "batch-" + std::to_string(unix_ms());
        const fs::path list = o.root / "batches" / (stem + ".list");
        const fs::path script = o.root / "batches" / (stem + ".sh");
        std::string lines;
        for (const db::JobRow& j : batch) lines += folder_of(j.id).dir.string() + "\n";
        write_file_atomic(list, lines);
        write_file_atomic(script, batch_script(o.vsl_binary, list));
        fs::permissions(script, fs::perms::owner_exec, fs::perm_options::add);

        const CommandResult r =
            o.run(sbatch_command(o.slurm, script, batch.size(), o.root / "logs", o.root));
        const auto array_id = r.status == 0 ? parse_sbatch_job_id(r.out) : std::nullopt;
        if (!array_id) {
            const std::string why = "sbatch failed (status " + std::to_string(r.status) +
                                    "): " + first_line(r.err.empty() ? r.out : r.err);
            note_error(why);
            for (const db::JobRow& j : batch) db().set_stage(j.id, "slurm: " + why);
            return;
        }
        auto tx = db().transaction();
        for (std::size_t i = 0; i < batch.size(); ++i) {
            const std::string task = *array_id + "_" + std::to_string(i);
            db().set_external_id(batch[i].id, task);
            db().set_stage(batch[i].id, "slurm: submitted as " + task);
        }
        tx.commit();
        spdlog::info("slurm executor: {} job{} submitted as array {}", batch.size(),
                     batch.size() == 1 ? "" : "s", *array_id);
    }

    // ---- 2. following the tasks -----------------------------------------------------------

    std::optional<std::map<std::string, SlurmTask>> query_tasks() {
        const CommandResult r = o.run(squeue_command(o.slurm.job_name));
        if (r.status != 0) {
            // Without a picture of Slurm nothing is judged this round.
            note_error("squeue failed (status " + std::to_string(r.status) +
                       "): " + first_line(r.err));
            return std::nullopt;
        }
        std::map<std::string, SlurmTask> tasks;
        for (SlurmTask& t : parse_squeue(r.out)) tasks[t.id] = std::move(t);
        return tasks;
    }

    void scancel(const std::string& task) {
        const auto now = Clock::now();
        auto it = scancelled.find(task);
        if (it != scancelled.end() && now - it->second < std::chrono::seconds(10)) return;
        scancelled[task] = now;
        const CommandResult r = o.run(scancel_command(task));
        if (r.status != 0)
            note_error("scancel " + task + " failed: " + first_line(r.err));
        else
            spdlog::info("slurm executor: task {} cancelled", task);
    }

    void copy_progress(const db::JobRow& job) {
        std::optional<std::string> text;
        try {
            text = read_file_if_exists(folder_of(job.id).progress());
        } catch (const std::exception&) {
            return; // being replaced: the next round reads it
        }
        if (!text || progress_seen[job.id] == *text) return;
        try {
            const jobs::Progress p = read_progress(*text);
            db().update_progress(job.id, std::clamp(p.fraction, 0.0, 1.0),
                                 p.eta_s >= 0 ? std::optional<double>(p.eta_s) : std::nullopt,
                                 p.stage);
            progress_seen[job.id] = *text;
        } catch (const json::exception&) {
        }
    }

    /// A running task's series so far (series.bin) into the store, when the file changed; the
    /// result replaces them.
    void copy_series(const db::JobRow& job) {
        const JobFolder folder = folder_of(job.id);
        std::error_code ec;
        const auto stamp = std::filesystem::last_write_time(folder.series(), ec);
        if (ec || series_seen[job.id] == stamp) return;
        try {
            const auto bytes = read_file_if_exists(folder.series());
            if (!bytes) return;
            const jobs::JobOutput partial = decode_output(*bytes);
            auto tx = db().transaction();
            for (const jobs::Series& s : partial.series)
                if (!s.data.empty() && !s.data.front().empty())
                    db().write_series(job.id, s.name, s.columns, s.data);
            tx.commit();
            series_seen[job.id] = stamp;
        } catch (const std::exception& e) {
            spdlog::debug("slurm executor: job {}: series so far not read: {}", job.id, e.what());
        }
    }

    /// The task's snapshots written since the last round into the store (the job is running
    /// there, as Store::put_snapshot needs); a file is read once.
    void copy_snapshots(const db::JobRow& job) {
        const JobFolder folder = folder_of(job.id);
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(folder.snapshots(), ec)) {
            const fs::path& path = entry.path();
            if (path.extension() != ".bin" || !snapshots_seen[job.id].insert(path).second) continue;
            try {
                store_snapshot(db(), job.id, decode_snapshot_file(*read_file_if_exists(path)));
            } catch (const std::exception& e) {
                snapshots_seen[job.id].erase(path); // being written: the next round reads it
                spdlog::debug("slurm executor: job {}: snapshot {} not read: {}", job.id,
                              path.string(), e.what());
            }
        }
    }

    /// Stores the result in the folder: done, in one transaction.
    void ingest(const db::JobRow& job, const JobFolder& folder) {
        std::optional<db::JobResult> result;
        jobs::JobSpec spec;
        try {
            spec = jobs::parse_stored_spec(job.spec_json);
        } catch (const jobs::StoredSpecError& e) {
            db().fail_job(job.id, stored_spec_reason("stored spec", e));
            return;
        }
        try {
            const jobs::JobOutput out = decode_output(*read_file_if_exists(folder.result()));
            result = job_result(out, spec, job.id);
        } catch (const std::exception& e) {
            db().fail_job(job.id,
                          std::string("slurm: the task's result file is unreadable: ") + e.what());
            return;
        }
        auto tx = db().transaction();
        db().start_external(job.id, "slurm:" + job.external_id.value_or("?"));
        copy_snapshots(job);
        const bool stored = db().finish_job(job.id, *result);
        tx.commit();
        if (stored) spdlog::info("slurm executor: job {} done ({})", job.id, *job.external_id);
    }

    /// "task 4711_3 FAILED (NonZeroExitCode, exit code 0:9, on node7)": what Slurm says about
    /// a task's end, asking scontrol (or sacct) for what squeue does not tell.
    std::string describe_end(const std::string& task, const std::optional<SlurmTask>& seen,
                             std::string& state) {
        std::string reason = seen ? seen->reason : "", exit_code, node = seen ? seen->node : "";
        state = seen ? seen->state : "";
        const CommandResult r = o.run(scontrol_show_command(task));
        if (r.status == 0) {
            auto f = parse_scontrol_record(r.out);
            if (!f["JobState"].empty()) state = f["JobState"];
            if (!f["Reason"].empty() && f["Reason"] != "None") reason = f["Reason"];
            exit_code = f["ExitCode"];
        } else if (!seen) {
            const CommandResult a = o.run(sacct_command(task));
            if (a.status == 0) {
                if (auto s = parse_sacct(a.out, task)) {
                    state = s->first;
                    exit_code = s->second;
                }
            }
        }
        if (state.empty()) return "task " + task + " is no longer known to Slurm";
        std::string details;
        for (const std::string& d : {reason, exit_code.empty() ? "" : "exit code " + exit_code,
                                     node.empty() ? "" : "on " + node})
            if (!d.empty()) details += (details.empty() ? "" : ", ") + d;
        return "task " + task + " " + state + (details.empty() ? "" : " (" + details + ")");
    }

    /// A task that ended without leaving a verdict in the folder.
    void judge_end(const db::JobRow& job, const std::optional<SlurmTask>& seen) {
        const auto now = Clock::now();
        const auto since = ended_since.try_emplace(job.id, now).first->second;
        // A task asked to stop has ended as asked: no requeue or late file to wait for.
        if (!job.cancel_requested && now - since < o.settle) return;
        ended_since.erase(job.id);
        const std::string task = *job.external_id;
        std::string state;
        const std::string what = describe_end(task, seen, state);
        const TaskPhase phase = state.empty() ? TaskPhase::transient : task_phase(state);
        if (phase == TaskPhase::waiting || phase == TaskPhase::running) return; // requeued
        if (job.cancel_requested) {
            db().cancel_job(job.id);
            spdlog::info("slurm executor: job {} cancelled ({})", job.id, what);
            return;
        }
        const JobFolder folder = folder_of(job.id);
        if (phase == TaskPhase::fatal || phase == TaskPhase::cancelled) {
            db().fail_job(job.id,
                          "slurm: " + what +
                              (phase == TaskPhase::cancelled
                                   ? ": cancelled outside the service"
                                   : "; the last checkpoint is kept in " + folder.dir.string()));
            return;
        }
        std::string why = what;
        if (count_starts(folder) == 0)
            why += "; the task never started in " + folder.dir.string() +
                   ": is that folder shared with the nodes, and " + o.vsl_binary + " there?";
        else if (phase == TaskPhase::completed)
            why += " without a result in " + folder.dir.string();
        if (job.attempts >= o.max_attempts) {
            db().fail_job(job.id, "slurm: gave up after " + std::to_string(job.attempts) +
                                      " attempts; the last: " + why);
            return;
        }
        auto tx = db().transaction();
        db().requeue_job(job.id);
        db().set_external_id(job.id, std::nullopt);
        db().set_stage(job.id, "slurm: " + why +
                                   "; submitted again, to resume from its "
                                   "last checkpoint");
        tx.commit();
        spdlog::warn("slurm executor: job {}: {}; submitting it again (attempt {} of {})", job.id,
                     why, job.attempts + 1, o.max_attempts);
    }

    void follow(const std::map<std::string, SlurmTask>& tasks) {
        db::JobFilter f;
        f.states = {db::JobState::queued, db::JobState::running};
        f.executor = "slurm";
        for (const db::JobRow& job : db().list_jobs(f)) {
            if (!job.external_id) continue;
            const JobFolder folder = folder_of(job.id);
            // A verdict in the folder decides, whatever Slurm says now.
            if (fs::exists(folder.result())) {
                ingest(job, folder);
                continue;
            }
            if (auto failure = read_file_if_exists(folder.failure())) {
                std::string reason = "the job failed (unreadable failure.json)";
                try {
                    reason = json::parse(*failure).value("error", reason);
                } catch (const json::exception&) {
                }
                db().fail_job(job.id, reason);
                continue;
            }
            const auto it = tasks.find(*job.external_id);
            const std::optional<SlurmTask> seen =
                it == tasks.end() ? std::nullopt : std::optional(it->second);
            const TaskPhase phase = seen ? task_phase(seen->state) : TaskPhase::transient;
            if (phase == TaskPhase::waiting) {
                ended_since.erase(job.id);
                if (job.state == db::JobState::running) db().requeue_job(job.id); // Slurm did
                db().set_stage(job.id, "slurm: " + seen->state +
                                           (seen->reason.empty() ? "" : " (" + seen->reason + ")"));
            } else if (phase == TaskPhase::running) {
                ended_since.erase(job.id);
                db().start_external(job.id, "slurm:" + seen->id + "@" + seen->node);
                copy_progress(job);
                copy_series(job);
                copy_snapshots(job);
                if (job.cancel_requested) scancel(seen->id);
            } else {
                judge_end(job, seen);
            }
        }
    }

    // ---- 3. tasks that no job wants -------------------------------------------------------

    void cancel_strays(const std::map<std::string, SlurmTask>& tasks) {
        for (const auto& [id, t] : tasks) {
            const TaskPhase phase = task_phase(t.state);
            if (phase != TaskPhase::waiting && phase != TaskPhase::running) continue;
            const auto job = db().find_external(id);
            if (!job || job->state == db::JobState::done || job->state == db::JobState::failed ||
                job->state == db::JobState::cancelled)
                scancel(id);
        }
    }

    void poll_once() {
        try {
            submit_queued();
            if (auto tasks = query_tasks()) {
                follow(*tasks);
                cancel_strays(*tasks);
            }
            std::lock_guard lock(mutex);
            ++polls;
        } catch (const std::exception& e) {
            note_error(e.what()); // e.g. a busy database: the next round tries again
        }
    }

    void run() {
        std::unique_lock lock(mutex);
        while (!stopping) {
            lock.unlock();
            poll_once();
            lock.lock();
            wake.wait_for(lock, o.poll_interval, [this] { return stopping; });
        }
    }
};

SlurmExecutor::SlurmExecutor(SlurmExecutorOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}

SlurmExecutor::~SlurmExecutor() {
    stop();
}

void SlurmExecutor::start() {
    if (impl_->thread.joinable()) return;
    impl_->store.reset(); // a Store belongs to one thread: the loop opens its own
    impl_->thread = std::thread([this] { impl_->run(); });
    spdlog::info("slurm executor: shared folder {}, job name {}", impl_->o.root.string(),
                 impl_->o.slurm.job_name);
}

void SlurmExecutor::stop() {
    if (!impl_->thread.joinable()) return;
    {
        std::lock_guard lock(impl_->mutex);
        impl_->stopping = true;
    }
    impl_->wake.notify_all();
    impl_->thread.join();
    impl_->store.reset();
}

void SlurmExecutor::poll_once() {
    impl_->poll_once();
}

json SlurmExecutor::status() const {
    std::lock_guard lock(impl_->mutex);
    return {{"root", impl_->o.root.string()},
            {"job_name", impl_->o.slurm.job_name},
            {"polls", impl_->polls},
            {"last_error", impl_->last_error.empty() ? json() : json(impl_->last_error)}};
}

} // namespace vsl::service
