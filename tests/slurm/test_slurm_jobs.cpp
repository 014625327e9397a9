// Jobs on the real Slurm of this machine (scripts/slurm_local.sh), through the REST API: the
// result of a Slurm task (its snapshots too) equals the local executor's bit for bit; a task killed
// mid-job (kill -9 of its process, or scancel --signal=KILL and a requeue) resumes from its
// checkpoint to the same result; a cancel reaches Slurm. PRAGMA integrity_check after each.
#include "slurm_fixtures.hpp"

#include <csignal>
#include <thread>

using namespace vsl::service;
using namespace vsl::service::test;
using namespace std::chrono_literals;

namespace {

/// The task's Slurm state as squeue tells it.
std::string slurm_state(const std::string& task, const std::string& job_name) {
    const auto r = run_command({"squeue", "--noheader", "--array", "--states=all",
                                "--name=" + job_name, "--format=%i %T"});
    std::istringstream in(r.out);
    for (std::string id, state; in >> id >> state;)
        if (id == task) return state;
    return "";
}

/// Waits until the job runs on Slurm and its folder holds a checkpoint from this attempt.
void wait_running_with_checkpoint(Client& c, const JobFolder& folder, std::int64_t id) {
    REQUIRE(wait_until(
        [&] {
            const json j = c.job(id);
            return j["state"] == "running" && std::filesystem::exists(folder.checkpoint()) &&
                   j["progress"].get<double>() > 0.2;
        },
        120s, 50ms));
}

} // namespace

TEST_CASE("a job run as a Slurm task stores the local executor's result, bit for bit", "[slurm]") {
    SlurmService service;
    Client c = service.client();
    const json spec = small_spec();
    const auto on_slurm = service.submit(spec, "slurm");
    const auto here = service.submit(spec, "local");
    const json s = c.wait_finished(on_slurm, 180s);
    const json l = c.wait_finished(here, 180s);
    INFO(s.dump());
    REQUIRE(s["state"] == "done");
    REQUIRE(l["state"] == "done");
    CHECK(s["executor"] == "slurm");
    CHECK(l["executor"] == "local");
    CHECK(s["external_id"].get<std::string>().find('_') != std::string::npos);
    CHECK(s["worker"].get<std::string>().rfind("slurm:", 0) == 0);
    CHECK(s["attempts"] == 1);
    CHECK(s["summary"] == l["summary"]);
    auto store = service.store();
    CHECK(same_result_bits(store, on_slurm, here));
    // and the same snapshots for the 3D view: the one before loading, those between, the end
    const auto slurm_snaps = store.list_snapshots(on_slurm),
               local_snaps = store.list_snapshots(here);
    REQUIRE(local_snaps.size() >= 3);
    REQUIRE(slurm_snaps.size() == local_snaps.size());
    for (std::size_t i = 0; i < local_snaps.size(); ++i) {
        CHECK(slurm_snaps[i].record == local_snaps[i].record);
        CHECK(slurm_snaps[i].end == local_snaps[i].end);
        CHECK(store.get_snapshot(on_slurm, slurm_snaps[i].record)->data ==
              store.get_snapshot(here, local_snaps[i].record)->data);
    }
    CHECK(slurm_state(s["external_id"], service.job_name()) == "COMPLETED");
    CHECK(store.integrity_check() == "ok");
}

TEST_CASE("kill -9 of a Slurm task: it resumes from its checkpoint with its result unchanged",
          "[slurm]") {
    SlurmService service;
    Client c = service.client();
    // long enough to be caught running: at I = 0.005 the job ended within 2.5 s (faster steps
    // since 2026-12-22), before the service saw it running past 0.2
    const json spec = checkpointed_spec(0.12, 1500, 0.0005);
    const auto id = service.submit(spec, "slurm");
    const JobFolder folder = service.folder(id);
    wait_running_with_checkpoint(c, folder, id);
    const pid_t pid = last_task_pid(folder);
    REQUIRE(pid > 0);
    REQUIRE(::kill(pid, SIGKILL) == 0);

    const auto here = service.submit(spec, "local");
    const json j = c.wait_finished(id, 240s);
    INFO(j.dump());
    REQUIRE(j["state"] == "done");
    CHECK(j["attempts"] == 2); // submitted again by the service
    check_resumed_once(folder);
    REQUIRE(c.wait_finished(here, 180s)["state"] == "done");
    auto store = service.store();
    CHECK(same_result_bits(store, id, here));
    CHECK(store.integrity_check() == "ok");
}

TEST_CASE("scancel --signal=KILL and a requeue: the task resumes with its result unchanged",
          "[slurm]") {
    SlurmService service(1, 20s); // the requeue comes well within the settle time
    Client c = service.client();
    // 1500 spheres at I = 5e-4: the 500-sphere job ended within two seconds with the network's
    // time step, before the service saw it running past 20 % with a checkpoint, and the
    // 1500-sphere one at I = 0.005 within 2.5 s since 2026-12-22.
    const json spec = checkpointed_spec(0.12, 1500, 0.0005);
    const auto id = service.submit(spec, "slurm");
    const JobFolder folder = service.folder(id);
    wait_running_with_checkpoint(c, folder, id);
    const std::string task = c.job(id)["external_id"];
    REQUIRE(run_command({"scancel", "--signal=KILL", task}).status == 0);
    REQUIRE(wait_until([&] { return slurm_state(task, service.job_name()) == "CANCELLED"; }, 30s));
    // slurmd refuses to launch a job whose credential is no newer than its kill, to the
    // second ("Job credential revoked", the task then FAILED): a requeue started within the
    // second of the scancel lost the race on CI. Let a second pass first.
    std::this_thread::sleep_for(2s);
    REQUIRE(run_command({"scontrol", "requeue", task}).status == 0);
    // A requeued job may start again two minutes later, unless told otherwise (said again until
    // the controller has it pending).
    REQUIRE(wait_until(
        [&] {
            const std::string state = slurm_state(task, service.job_name());
            if (state != "PENDING") return state == "RUNNING" || state == "COMPLETED";
            run_command({"scontrol", "update", "jobid=" + task, "starttime=now"});
            return false;
        },
        180s, 1000ms)); // past Slurm's own two minutes if the update is not taken

    const auto here = service.submit(spec, "local");
    const json j = c.wait_finished(id, 240s);
    INFO(j.dump());
    REQUIRE(j["state"] == "done");
    CHECK(j["external_id"] == task); // the same task, run again by Slurm
    check_resumed_once(folder);
    REQUIRE(c.wait_finished(here, 180s)["state"] == "done");
    auto store = service.store();
    CHECK(same_result_bits(store, id, here));
    CHECK(store.integrity_check() == "ok");
}

TEST_CASE("cancelling a running Slurm job cancels its task", "[slurm]") {
    SlurmService service(0);
    Client c = service.client();
    const auto id = service.submit(checkpointed_spec(0.5), "slurm");
    REQUIRE(wait_until([&] { return c.job(id)["state"] == "running"; }, 120s, 50ms));
    const std::string task = c.job(id)["external_id"];
    CHECK(c.del("/api/jobs/" + std::to_string(id)).status == 202);
    const json j = c.wait_finished(id, 60s);
    CHECK(j["state"] == "cancelled");
    CHECK(slurm_state(task, service.job_name()) == "CANCELLED");
    CHECK(service.store().integrity_check() == "ok");
}
