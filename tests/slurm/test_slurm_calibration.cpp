// A reduced calibration on the real Slurm of this machine: each batch of evaluations is queued
// at once and submitted as one job array, and the search runs to its end as on local workers.
#include "slurm_fixtures.hpp"

#include <map>
#include <set>

using namespace vsl::service;
using namespace vsl::service::test;
using namespace std::chrono_literals;

TEST_CASE("a calibration's batches run on Slurm, each batch one array", "[slurm][campaign]") {
    SlurmService service(1);
    Client c = service.client();
    // The "laboratory": the project's own drained curves at Table 1's parameters, made locally.
    json lab = small_spec();
    lab["sample"]["generate"]["seed"] = 2;
    const std::int64_t job = service.submit(lab, "local");
    REQUIRE(c.wait_finished(job, 300s)["state"] == "done");
    const std::vector<std::string> columns = {"eps1", "q_kPa", "eps_v"};
    std::int64_t ref = 0;
    {
        auto store = service.store();
        const auto series = store.read_series(job, "main", columns);
        REQUIRE(series);
        ref = store.insert_reference({.name = "lab", .columns = columns, .data = series->data});
    }
    json state = lab["sample"]["generate"];
    state["seed"] = 1;
    state.erase("p0_kPa");
    json test = lab;
    for (const char* k : {"kind", "sample"}) test.erase(k);
    const json spec = {{"kind", "calibration"},
                       {"executor", "slurm"},
                       {"states", {{"dense", state}}},
                       {"references", {{{"id", ref}, {"state", "dense"}, {"p0_kPa", 300}}}},
                       {"test", test},
                       {"parameters", {{"eta_r", {{"min", 0.05}, {"max", 1.0}, {"start", 0.8}}}}},
                       {"budget", 4},
                       {"batch", 2}};
    const Reply posted = c.post("/api/campaigns", spec.dump());
    INFO(posted.text);
    REQUIRE(posted.status == 201);
    const json view = wait_campaign(c, posted.body["id"], 900s);
    INFO(view.dump(1).substr(0, 3000));
    REQUIRE(view["state"] == "done");
    const json& evals = view["calibration"]["evaluations"];
    REQUIRE(evals.size() >= 2);
    // The jobs of one batch (the evaluations asked together) share one Slurm array.
    std::map<std::string, std::set<std::string>> arrays_of_batch;
    for (const json& j : view["jobs"]) {
        const json row = c.job(j["id"]);
        CHECK(row["executor"] == "slurm");
        const std::string task = row["external_id"];
        const std::size_t batch = j["tags"]["eval"].get<std::size_t>() / 2;
        arrays_of_batch[std::to_string(batch)].insert(task.substr(0, task.find('_')));
    }
    for (const auto& [batch, arrays] : arrays_of_batch) CHECK(arrays.size() == 1);
    CHECK(view["calibration"]["best"]["objective"].get<double>() <=
          evals[0]["objective"].get<double>());
}
