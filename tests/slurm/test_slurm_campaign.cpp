// A liquefaction campaign on the real Slurm of this machine, through the REST API: the same
// campaign request with "executor": "slurm" and "executor": "local" gives the same jobs with the
// same results, bit for bit, and the same curve; cancelling a campaign cancels its Slurm tasks.
#include "slurm_fixtures.hpp"

using namespace vsl::service;
using namespace vsl::service::test;
using namespace std::chrono_literals;

namespace {

/// Two amplitudes on one loose seed: a generation and two cyclic tests.
json small_liquefaction_curve(const std::string& executor) {
    json j = vsl::service::test::small_liquefaction_curve();
    j["amplitudes"] = {0.12, 0.16};
    j["seeds"] = {1};
    j["executor"] = executor;
    return j;
}

std::int64_t post_campaign(Client& c, const json& spec) {
    const Reply r = c.post("/api/campaigns", spec.dump());
    INFO(r.text);
    REQUIRE(r.status == 201);
    return r.body.at("id").get<std::int64_t>();
}

/// The Slurm tasks of this service's arrays still pending or running.
int active_tasks(const std::string& job_name) {
    const auto r = run_command({"squeue", "--noheader", "--array", "--name=" + job_name,
                                "--states=PENDING,RUNNING,CONFIGURING,COMPLETING", "--format=%i"});
    int n = 0;
    std::istringstream in(r.out);
    for (std::string id; in >> id;) ++n;
    return n;
}

} // namespace

TEST_CASE("a liquefaction campaign run by Slurm equals the local executor's, bit for bit",
          "[slurm][campaign]") {
    SlurmService service(1);
    Client c = service.client();
    const auto on_slurm = post_campaign(c, small_liquefaction_curve("slurm"));
    const auto here = post_campaign(c, small_liquefaction_curve("local"));
    const json s = wait_campaign(c, on_slurm, 600s);
    const json l = wait_campaign(c, here, 600s);
    INFO(s.dump(1));
    REQUIRE(s["state"] == "done");
    REQUIRE(l["state"] == "done");
    REQUIRE(s["jobs"].size() == 3);
    REQUIRE(l["jobs"].size() == 3);

    auto store = service.store();
    for (std::size_t i = 0; i < 3; ++i) {
        const std::int64_t a = s["jobs"][i]["id"], b = l["jobs"][i]["id"];
        const json ja = c.job(a), jb = c.job(b);
        CHECK(ja["executor"] == "slurm");
        CHECK(jb["executor"] == "local");
        CHECK(ja["worker"].get<std::string>().rfind("slurm:", 0) == 0);
        CHECK(same_result_bits(store, a, b));
    }
    // The campaign's own result: N_liq per run, per amplitude, the regression.
    const json& ls = s.at("liquefaction");
    const json& ll = l.at("liquefaction");
    REQUIRE(ls["runs"].size() == 2);
    for (std::size_t i = 0; i < 2; ++i) {
        CHECK(ls["runs"][i]["N_liq"] == ll["runs"][i]["N_liq"]);
        CHECK(ls["runs"][i]["liquefied"] == ll["runs"][i]["liquefied"]);
    }
    CHECK(ls["per_amplitude"] == ll["per_amplitude"]);
    CHECK(ls["regression"] == ll["regression"]);
    CHECK(store.integrity_check() == "ok");
}

TEST_CASE("cancelling a campaign cancels its Slurm tasks", "[slurm][campaign]") {
    SlurmService service(0);
    Client c = service.client();
    json spec = small_liquefaction_curve("slurm");
    spec["max_cycles"] = 1000; // long enough to be running when cancelled
    spec["amplitudes"] = {0.02, 0.03};
    const auto id = post_campaign(c, spec);
    const json posted = c.get("/api/campaigns/" + std::to_string(id)).body;
    const std::int64_t generation = posted["jobs"][0]["id"];
    REQUIRE(c.wait_finished(generation, 300s)["state"] == "done");
    json tests;
    const bool running = wait_until(
        [&] {
            tests = json::array();
            const json view = c.get("/api/campaigns/" + std::to_string(id)).body;
            for (const json& j : view["jobs"]) tests.push_back(c.job(j["id"]));
            for (const json& j : tests)
                if (j["state"] == "running") return true;
            return false;
        },
        120s, 100ms);
    if (!running) FAIL("no test of the campaign ran: " << tests.dump(1));
    CHECK(c.del("/api/campaigns/" + std::to_string(id)).status < 300);
    const json view = wait_campaign(c, id, 120s);
    INFO(view.dump(1));
    CHECK(view["state"] == "cancelled");
    CHECK(wait_until([&] { return active_tasks(service.job_name()) == 0; }, 60s, 250ms));
    CHECK(service.store().integrity_check() == "ok");
}
