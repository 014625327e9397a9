// The Slurm executor without Slurm: a fake answers sbatch, squeue, scontrol and scancel, and the
// tasks run in this process (run_task on the job's folder). Slurm's states onto ours, results
// ingested bit-identical to a local worker's, kills resubmitted and resumed, limits failing with
// Slurm's reason, cancels reaching Slurm; plus the parsers and the job-folder format.
#include "service_fixtures.hpp"

#include "service/queue/execution.hpp"
#include "service/queue/submit.hpp"
#include "service/slurm/job_folder.hpp"
#include "service/slurm/slurm.hpp"
#include "service/slurm/slurm_executor.hpp"
#include "service/slurm/task.hpp"

#include <cstring>
#include <map>

using namespace vsl::service;
using namespace vsl::service::test;
using vsl::db::JobState;
using vsl::db::Store;
using namespace std::chrono_literals;

namespace {

/// Slurm as far as the executor sees it: tasks by id, each in the state the test sets.
struct FakeSlurm {
    std::map<std::string, SlurmTask> tasks;
    std::map<std::string, std::string> exit_codes;
    std::vector<std::string> scancelled;
    std::vector<std::vector<std::string>> sbatches;
    int next_array = 100;
    bool down = false;

    CommandResult operator()(const std::vector<std::string>& argv) {
        const std::string& cmd = argv.at(0);
        if (down) return {1, "", "Unable to contact slurm controller (connect failure)"};
        if (cmd == "sbatch") {
            sbatches.push_back(argv);
            const std::string id = std::to_string(next_array++);
            std::size_t n = 0;
            for (const std::string& a : argv)
                if (a.rfind("--array=0-", 0) == 0) n = std::stoul(a.substr(10)) + 1;
            for (std::size_t i = 0; i < n; ++i) {
                const std::string t = id + "_" + std::to_string(i);
                tasks[t] = {t, "PENDING", "Priority", ""};
            }
            return {0, id + "\n", ""};
        }
        if (cmd == "squeue") {
            std::string out;
            for (const auto& [id, t] : tasks)
                out += id + "|" + t.state + "|" + (t.reason.empty() ? "None" : t.reason) + "|" +
                       t.node + "\n";
            return {0, out, ""};
        }
        if (cmd == "scontrol") {
            auto it = tasks.find(argv.back());
            if (it == tasks.end()) return {1, "", "slurm_load_jobs error: Invalid job id"};
            const SlurmTask& t = it->second;
            return {0,
                    "JobId=1 ArrayTaskId=0 JobState=" + t.state +
                        " Reason=" + (t.reason.empty() ? "None" : t.reason) +
                        " ExitCode=" + exit_codes[t.id] + " NodeList=" + t.node + "\n",
                    ""};
        }
        if (cmd == "scancel") {
            scancelled.push_back(argv.back());
            tasks[argv.back()].state = "CANCELLED";
            return {0, "", ""};
        }
        if (cmd == "sacct") return {1, "", "Slurm accounting storage is disabled"};
        return {127, "", cmd + ": not faked"};
    }

    void set(const std::string& id, const std::string& state, const std::string& reason = "",
             const std::string& exit_code = "0:0") {
        tasks[id].id = id;
        tasks[id].state = state;
        tasks[id].reason = reason;
        tasks[id].node = state == "PENDING" ? "" : "node7";
        exit_codes[id] = exit_code;
    }
};

struct Rig {
    TempDir dir;
    FakeSlurm slurm;
    Store store{dir.file("t.db")};
    std::unique_ptr<SlurmExecutor> executor;

    explicit Rig(std::chrono::milliseconds settle = 0ms) {
        SlurmExecutorOptions o;
        o.db_path = dir.file("t.db");
        o.root = dir.path() / "shared";
        o.vsl_binary = vsl_binary();
        o.settle = settle;
        o.slurm.partition = "debug";
        o.slurm.time_limit = "1:00:00";
        o.run = [this](const std::vector<std::string>& argv) { return slurm(argv); };
        executor = std::make_unique<SlurmExecutor>(o);
    }
    std::int64_t queue(const json& spec, const std::string& executor_name = "slurm") {
        std::vector<Problem> problems;
        Submission s = check_submission(store, spec, problems);
        REQUIRE(problems.empty());
        s.executor = executor_name;
        return queue_job(store, s);
    }
    vsl::db::JobRow job(std::int64_t id) { return *store.get_job(id); }
    JobFolder folder(std::int64_t id) { return JobFolder::of_job(dir.path() / "shared", id); }
    void poll() { executor->poll_once(); }
};

/// The same spec run by a local worker in the same store, for comparison.
std::int64_t run_locally(Rig& rig, const json& spec) {
    const auto id = rig.queue(spec, "local");
    auto row = rig.store.claim_next_job("test:1");
    REQUIRE(row);
    REQUIRE(row->id == id);
    REQUIRE(execute_job(rig.store, *row).outcome == Outcome::done);
    return id;
}

} // namespace

TEST_CASE("Slurm's states map onto the job's phases", "[service][slurm_executor]") {
    CHECK(task_phase("PENDING") == TaskPhase::waiting);
    CHECK(task_phase("REQUEUED") == TaskPhase::waiting);
    CHECK(task_phase("RUNNING") == TaskPhase::running);
    CHECK(task_phase("COMPLETING") == TaskPhase::running);
    CHECK(task_phase("COMPLETED") == TaskPhase::completed);
    CHECK(task_phase("FAILED") == TaskPhase::transient);
    CHECK(task_phase("NODE_FAIL") == TaskPhase::transient);
    CHECK(task_phase("PREEMPTED") == TaskPhase::transient);
    CHECK(task_phase("TIMEOUT") == TaskPhase::fatal);
    CHECK(task_phase("OUT_OF_MEMORY") == TaskPhase::fatal);
    CHECK(task_phase("CANCELLED by 0") == TaskPhase::cancelled);
    CHECK(task_phase("SOMETHING_NEW") == TaskPhase::transient);
}

TEST_CASE("Slurm's answers are parsed", "[service][slurm_executor]") {
    CHECK(parse_sbatch_job_id("4711\n") == "4711");
    CHECK(parse_sbatch_job_id("4711;cluster2\n") == "4711");
    CHECK_FALSE(parse_sbatch_job_id("sbatch: error: invalid partition").has_value());

    const auto tasks = parse_squeue("12_0|RUNNING|None|node1\n12_[1-3]|PENDING|Priority|\n"
                                    "12_4|PENDING|Resources|\n13|RUNNING|None|n2\n");
    REQUIRE(tasks.size() == 2); // the unsplit part of the array and a plain job are skipped
    CHECK(tasks[0].id == "12_0");
    CHECK(tasks[0].reason.empty());
    CHECK(tasks[0].node == "node1");
    CHECK(tasks[1].reason == "Resources");

    auto f = parse_scontrol_record("JobId=14 ArrayJobId=12 ArrayTaskId=2 JobState=FAILED "
                                   "Reason=NonZeroExitCode Dependency=(null) ExitCode=0:9\n");
    CHECK(f["JobState"] == "FAILED");
    CHECK(f["ExitCode"] == "0:9");
    CHECK(f["Reason"] == "NonZeroExitCode");

    const auto s = parse_sacct("12_2|TIMEOUT|0:0\n12_2.batch|CANCELLED|0:15\n", "12_2");
    REQUIRE(s);
    CHECK(s->first == "TIMEOUT");

    SlurmSettings settings;
    settings.job_name = "vsl-x";
    settings.partition = "short";
    settings.account = "soil";
    settings.time_limit = "2:00:00";
    settings.cpus_per_task = 4;
    settings.extra_args = {"--qos=low"};
    const auto c = sbatch_command(settings, "/s/b.sh", 3, "/s/logs", "/s");
    for (const char* want :
         {"--array=0-2", "--requeue", "--open-mode=append", "--partition=short", "--account=soil",
          "--time=2:00:00", "--cpus-per-task=4", "--qos=low", "--job-name=vsl-x"})
        CHECK(std::find(c.begin(), c.end(), want) != c.end());
    CHECK(c.back() == "/s/b.sh");
    CHECK(shell_quote("it's") == "'it'\\''s'");
}

TEST_CASE("a job's output survives its result file bit for bit", "[service][slurm_executor]") {
    vsl::jobs::JobOutput out;
    out.summary = {{"q_peak_kPa", 0.1 + 0.2}, {"n", 3}, {"label", "x"}};
    out.series.push_back({"main", {"eps1", "q"}});
    out.series[0].add({1e-300, -0.0});
    out.series[0].add({3.141592653589793, 1.0 / 3.0});
    out.sample = vsl::jobs::SampleOutput{std::string("\0\1\2bytes", 8), {{"n0", 0.37}}};
    const auto back = decode_output(encode_output(out));
    CHECK(back.summary.dump() == out.summary.dump());
    REQUIRE(back.series.size() == 1);
    CHECK(back.series[0].columns == out.series[0].columns);
    for (std::size_t c = 0; c < 2; ++c)
        CHECK(std::memcmp(back.series[0].data[c].data(), out.series[0].data[c].data(),
                          2 * sizeof(double)) == 0);
    REQUIRE(back.sample);
    CHECK(back.sample->state == out.sample->state);
    CHECK_THROWS(decode_output(encode_output(out).substr(0, 30)));
    CHECK_THROWS(decode_output("not a result"));
}

TEST_CASE("a task stopped mid-job resumes from its folder's checkpoint to the same bits",
          "[service][slurm_executor]") {
    TempDir dir;
    auto make = [&](const std::string& name) {
        const JobFolder f{dir.path() / name};
        std::filesystem::create_directories(f.dir);
        std::vector<Problem> problems;
        const auto spec = vsl::jobs::parse_spec(checkpointed_spec(0.05, 300), problems);
        write_file_atomic(f.spec(), vsl::jobs::canonical_spec(spec).dump());
        return f;
    };
    const JobFolder whole = make("whole"), split = make("split");
    REQUIRE(run_task(whole.dir).outcome == TaskOutcome::done);

    std::atomic<bool> stop{false};
    std::thread watcher([&] {
        wait_until([&] { return std::filesystem::exists(split.checkpoint()); }, 60s, 5ms);
        stop = true;
    });
    TaskOptions o;
    o.stop = &stop;
    const TaskResult first = run_task(split.dir, o);
    watcher.join();
    REQUIRE(first.outcome == TaskOutcome::stopped);
    CHECK_FALSE(std::filesystem::exists(split.result()));
    REQUIRE(run_task(split.dir).outcome == TaskOutcome::done);
    CHECK(*read_file_if_exists(split.result()) == *read_file_if_exists(whole.result()));
    const std::string starts = *read_file_if_exists(split.starts());
    CHECK(std::count(starts.begin(), starts.end(), '\n') == 2);
    CHECK(starts.find(" fresh\n") < starts.find(" resumed\n"));
    // A task of a folder that holds a verdict ends at once (a stray duplicate of a requeue).
    CHECK(run_task(split.dir).outcome == TaskOutcome::done);
}

TEST_CASE("a running task writes its series so far to its folder", "[service][slurm_executor]") {
    TempDir dir;
    const JobFolder f{dir.path() / "job"};
    std::filesystem::create_directories(f.dir);
    std::vector<Problem> problems;
    // The runner hands the series on at most every 200 ms of wall time: the test stage must
    // outlast that (about 0.8 s here; at I = 0.005 and 300 spheres it took under 0.2 s).
    const auto spec = vsl::jobs::parse_spec(checkpointed_spec(0.1, 1000, 0.0005), problems);
    write_file_atomic(f.spec(), vsl::jobs::canonical_spec(spec).dump());
    TaskOptions o;
    o.series_interval = 0ms;
    REQUIRE(run_task(f.dir, o).outcome == TaskOutcome::done);
    const auto bytes = read_file_if_exists(f.series());
    REQUIRE(bytes);
    const auto partial = decode_output(*bytes);
    const auto result = decode_output(*read_file_if_exists(f.result()));
    REQUIRE(!partial.series.empty());
    const auto& main = partial.series.front();
    INFO(main.name);
    REQUIRE(!main.data.front().empty());
    CHECK(main.data.front().size() <= result.series.front().data.front().size());
    // what was written so far is the start of the result
    for (std::size_t c = 0; c < main.data.size(); ++c)
        for (std::size_t r = 0; r < main.data[c].size(); ++r)
            REQUIRE(main.data[c][r] == result.series.front().data[c][r]);
}

TEST_CASE("queued Slurm jobs go to Slurm as one array, and local workers never claim them",
          "[service][slurm_executor]") {
    Rig rig;
    const auto a = rig.queue(small_spec());
    const auto b = rig.queue(small_spec());
    const auto local = rig.queue(small_spec(), "local");
    rig.poll();
    REQUIRE(rig.slurm.sbatches.size() == 1);
    const auto& sb = rig.slurm.sbatches[0];
    CHECK(std::find(sb.begin(), sb.end(), "--array=0-1") != sb.end());
    CHECK(std::find(sb.begin(), sb.end(), "--partition=debug") != sb.end());
    CHECK(rig.job(a).external_id == "100_0");
    CHECK(rig.job(b).external_id == "100_1");
    CHECK(rig.job(a).attempts == 1);
    CHECK(rig.job(a).state == JobState::queued);
    CHECK(rig.job(a).stage == "slurm: PENDING (Priority)");
    CHECK_FALSE(rig.job(local).external_id);
    // the stored spec, with the snapshots a local worker takes when it does not say
    json task_spec = json::parse(rig.job(a).spec_json);
    task_spec["snapshots"] = vsl::jobs::default_snapshots;
    CHECK(json::parse(*read_file_if_exists(rig.folder(a).spec())) == task_spec);
    // the batch script maps task i to line i + 1 of its list: the folders in order
    const std::string list_file = sb.back().substr(0, sb.back().size() - 3) + ".list";
    CHECK(*read_file_if_exists(list_file) ==
          rig.folder(a).dir.string() + "\n" + rig.folder(b).dir.string() + "\n");

    auto claimed = rig.store.claim_next_job("w");
    REQUIRE(claimed);
    CHECK(claimed->id == local);
    CHECK_FALSE(rig.store.claim_next_job("w"));
    rig.poll();
    CHECK(rig.slurm.sbatches.size() == 1); // nothing submitted twice
}

TEST_CASE("a Slurm task is followed to done: its result equals a local worker's, bit for bit",
          "[service][slurm_executor]") {
    Rig rig;
    const auto id = rig.queue(checkpointed_spec(0.02, 300));
    rig.poll();
    rig.slurm.set("100_0", "RUNNING");
    rig.poll();
    CHECK(rig.job(id).state == JobState::running);
    CHECK(rig.job(id).worker == "slurm:100_0@node7");
    write_file_atomic(rig.folder(id).progress(), progress_text({0.25, 12, "drained"}));
    vsl::jobs::JobOutput so_far; // what a running task writes every few seconds
    so_far.series.push_back({"main", {"eps1", "q_kPa"}});
    so_far.series[0].data = {{0, 0.001, 0.002}, {0, 50, 90}};
    write_file_atomic(rig.folder(id).series(), encode_output(so_far));
    rig.poll();
    CHECK(rig.job(id).progress == 0.25);
    CHECK(rig.job(id).stage == "drained");
    const auto partial = rig.store.read_series(id, "main");
    REQUIRE(partial);
    CHECK(partial->data == so_far.series[0].data);

    REQUIRE(run_task(rig.folder(id).dir).outcome == TaskOutcome::done);
    rig.slurm.set("100_0", "COMPLETED");
    rig.poll();
    const auto done = rig.job(id);
    CHECK(done.state == JobState::done);
    CHECK(done.progress == 1);
    const auto local = run_locally(rig, checkpointed_spec(0.02, 300));
    CHECK(same_result_bits(rig.store, id, local));
    CHECK(rig.store.integrity_check() == "ok");
}

TEST_CASE("a task that finished between two polls is ingested all the same",
          "[service][slurm_executor]") {
    Rig rig;
    const auto id = rig.queue(small_spec());
    rig.poll();
    REQUIRE(run_task(rig.folder(id).dir).outcome == TaskOutcome::done);
    rig.slurm.tasks.clear(); // and the controller forgot it already
    rig.poll();
    CHECK(rig.job(id).state == JobState::done);
    CHECK(rig.job(id).started_ms.has_value());
}

TEST_CASE("a task killed without a verdict is submitted again, up to max_attempts",
          "[service][slurm_executor]") {
    Rig rig;
    const auto id = rig.queue(small_spec());
    rig.poll();
    for (int attempt = 1; attempt <= 3; ++attempt) {
        const std::string task = std::to_string(99 + attempt) + "_0";
        REQUIRE(rig.job(id).external_id == task);
        CHECK(rig.job(id).attempts == attempt);
        rig.slurm.set(task, "RUNNING");
        rig.poll();
        REQUIRE(rig.job(id).state == JobState::running);
        rig.slurm.set(task, "FAILED", "JobLaunchFailure", "0:9");
        rig.poll(); // judged: back to the queue, then submitted again in the next round
        if (attempt < 3) {
            CHECK(rig.job(id).state == JobState::queued);
            CHECK_FALSE(rig.job(id).external_id);
            CHECK(rig.job(id).stage.find("FAILED (JobLaunchFailure, exit code 0:9, on node7)") !=
                  std::string::npos);
            rig.poll();
        }
    }
    const auto failed = rig.job(id);
    CHECK(failed.state == JobState::failed);
    INFO(failed.error.value_or(""));
    CHECK(failed.error.value_or("").find("gave up after 3 attempts") != std::string::npos);
    CHECK(failed.error.value_or("").find("never started") != std::string::npos);
}

TEST_CASE("a task killed and requeued within the settle time is followed, not resubmitted",
          "[service][slurm_executor]") {
    Rig rig(300ms);
    const auto id = rig.queue(small_spec());
    rig.poll();
    rig.slurm.set("100_0", "RUNNING");
    rig.poll();
    rig.slurm.set("100_0", "CANCELLED", "", "0:9"); // scancel --signal=KILL
    rig.poll();
    CHECK(rig.job(id).state == JobState::running);  // not judged yet
    rig.slurm.set("100_0", "PENDING", "BeginTime"); // scontrol requeue
    rig.poll();
    CHECK(rig.job(id).state == JobState::queued);
    CHECK(rig.job(id).external_id == "100_0");
    CHECK(rig.job(id).stage == "slurm: PENDING (BeginTime)");
    std::this_thread::sleep_for(400ms);
    rig.poll();
    CHECK(rig.job(id).state == JobState::queued);
    CHECK(rig.slurm.sbatches.size() == 1);
}

TEST_CASE("time and memory limits fail the job with Slurm's reason", "[service][slurm_executor]") {
    Rig rig;
    const auto t = rig.queue(small_spec());
    const auto m = rig.queue(small_spec());
    rig.poll();
    rig.slurm.set("100_0", "TIMEOUT", "TimeLimit", "0:15");
    rig.slurm.set("100_1", "OUT_OF_MEMORY", "OutOfMemory", "0:125");
    rig.poll();
    CHECK(rig.job(t).state == JobState::failed);
    CHECK(rig.job(t).error == "slurm: task 100_0 TIMEOUT (TimeLimit, exit code 0:15, on node7); "
                              "the last checkpoint is kept in " +
                                  rig.folder(t).dir.string());
    CHECK(rig.job(m).state == JobState::failed);
    CHECK(rig.job(m).error.value_or("").find("OUT_OF_MEMORY (OutOfMemory") != std::string::npos);
}

TEST_CASE("cancelling a job cancels its Slurm task", "[service][slurm_executor]") {
    Rig rig;
    const auto running = rig.queue(small_spec());
    const auto pending = rig.queue(small_spec());
    rig.poll();
    rig.slurm.set("100_0", "RUNNING");
    rig.poll();
    CHECK(rig.store.request_cancel(running) == JobState::running);
    CHECK(rig.store.request_cancel(pending) == JobState::cancelled); // queued: at once
    rig.poll();
    CHECK(rig.slurm.scancelled == std::vector<std::string>{"100_0", "100_1"});
    rig.poll();
    CHECK(rig.job(running).state == JobState::cancelled);
    CHECK(rig.slurm.scancelled.size() == 2); // asked once
}

TEST_CASE("without an answer from Slurm nothing is judged", "[service][slurm_executor]") {
    Rig rig;
    const auto id = rig.queue(small_spec());
    rig.poll();
    rig.slurm.set("100_0", "RUNNING");
    rig.poll();
    rig.slurm.tasks.clear();
    rig.slurm.down = true;
    rig.poll();
    CHECK(rig.job(id).state == JobState::running);
    CHECK(rig.executor->status()["last_error"].get<std::string>().find("squeue failed") !=
          std::string::npos);
    const auto other = rig.queue(small_spec());
    rig.poll(); // sbatch fails too: the job waits, saying why
    CHECK(rig.job(other).state == JobState::queued);
    CHECK(rig.job(other).stage.find("sbatch failed") != std::string::npos);
}

TEST_CASE("a test on a stored sample gets it in its folder, and the job's own failure comes back",
          "[service][slurm_executor]") {
    Rig rig;
    vsl::db::NewSample s;
    s.name = "not a packing";
    s.metadata_json = R"({"n0":0.37})";
    s.packing = {1, 2, 3};
    const auto sid = rig.store.insert_sample(s);
    json spec = small_spec();
    spec["sample"] = {{"id", sid}};
    const auto id = rig.queue(spec);
    rig.poll();
    const auto bytes = read_file_if_exists(rig.folder(id).sample(sid));
    REQUIRE(bytes);
    const auto back = decode_sample(*bytes);
    CHECK(back.state == std::string("\1\2\3"));
    CHECK(back.meta["n0"] == 0.37);

    const TaskResult r = run_task(rig.folder(id).dir);
    CHECK(r.outcome == TaskOutcome::failed);
    rig.slurm.set("100_0", "FAILED", "NonZeroExitCode", "1:0");
    rig.poll();
    CHECK(rig.job(id).state == JobState::failed);
    CHECK(rig.job(id).error == r.message);
}

TEST_CASE("a Slurm job waiting for another job's sample is submitted once that job is done",
          "[service][slurm_executor]") {
    Rig rig;
    const auto gen = rig.queue(small_spec(), "local");
    json spec = small_spec();
    spec["sample"] = {{"job", gen}};
    const auto test = rig.queue(spec);
    CHECK(rig.job(test).depends_on == gen);
    rig.poll();
    CHECK(rig.slurm.sbatches.empty());
    auto claimed = rig.store.claim_next_job("w");
    REQUIRE(claimed->id == gen);
    vsl::db::JobResult made;
    vsl::db::NewSample sample;
    sample.name = "made";
    sample.packing = {4, 5};
    made.sample = sample;
    REQUIRE(rig.store.finish_job(gen, made));
    rig.poll();
    CHECK(rig.slurm.sbatches.size() == 1);
    const auto bytes = read_file_if_exists(rig.folder(test).job_sample(gen));
    REQUIRE(bytes);
    CHECK(decode_sample(*bytes).state == std::string("\4\5"));
}

TEST_CASE("a service without the Slurm executor refuses Slurm jobs and campaigns",
          "[service][slurm_executor]") {
    LiveService service(0);
    Client c = service.client();
    const Reply job = c.post("/api/jobs?executor=slurm", small_spec().dump());
    CHECK(job.status == 400);
    check_error_shape(job.body, "bad_request");
    CHECK(job.body["error"]["problems"][0]["field"] == "executor");
    const Reply campaign = c.post("/api/campaigns", R"({"kind":"liquefaction_curve",
        "sample":{"generate":{"spheres":300}},"amplitudes":[0.1],"seeds":[1],"executor":"slurm"})");
    CHECK(campaign.status == 400);
    CHECK(campaign.body["error"]["problems"][0]["field"] == "executor");
    const Reply local = c.post("/api/jobs", small_spec().dump());
    REQUIRE(local.status == 201);
    CHECK(local.body["executor"] == "local");
    CHECK(c.job(local.body["id"])["executor"] == "local");
}

TEST_CASE("a restarted service follows the Slurm tasks it submitted before",
          "[service][slurm_executor]") {
    Rig rig;
    const auto id = rig.queue(small_spec());
    rig.poll();
    rig.slurm.set("100_0", "RUNNING");
    rig.poll();
    SlurmExecutorOptions o;
    o.db_path = rig.dir.file("t.db");
    o.root = rig.dir.path() / "shared";
    o.vsl_binary = vsl_binary();
    o.settle = 0ms;
    o.run = [&rig](const std::vector<std::string>& argv) { return rig.slurm(argv); };
    rig.executor = std::make_unique<SlurmExecutor>(o); // the old one is gone, with its memory
    REQUIRE(run_task(rig.folder(id).dir).outcome == TaskOutcome::done);
    rig.slurm.set("100_0", "COMPLETED");
    rig.poll();
    CHECK(rig.job(id).state == JobState::done);
    CHECK(rig.slurm.sbatches.size() == 1);
}
