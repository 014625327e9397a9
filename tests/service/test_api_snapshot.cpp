// The routes of issue 23: a job's sample in 3D (GET /api/jobs/{id}/snapshot, JSON and .vtu) and
// references converted to the series' units on upload; those of issue 38: a test's snapshots
// (/snapshots, /snapshots/{index}, its fabric), and the snapshots a resumed job keeps.
#include "service_fixtures.hpp"

#include "service/queue/execution.hpp"

#include <atomic>
#include <cmath>

using namespace vsl::service;
using namespace vsl::service::test;
using nlohmann::json;

namespace {

Request get(std::string path, std::map<std::string, std::string> query = {}) {
    Request r;
    r.method = "GET";
    r.path = std::move(path);
    r.query = std::move(query);
    return r;
}

Request post(std::string path, std::map<std::string, std::string> query, std::string body) {
    Request r = get(std::move(path), std::move(query));
    r.method = "POST";
    // The media types the request guard accepts: CSV for references, JSON elsewhere.
    r.headers["Content-Type"] = r.path == "/api/references" ? "text/csv" : "application/json";
    r.body = std::move(body);
    return r;
}

} // namespace

TEST_CASE("a job's snapshot: its sample's spheres and contact forces, as JSON and .vtu",
          "[service][api][snapshot]") {
    TempDir dir;
    Api api({.db_path = dir.file("t.db")});
    vsl::db::Store store(api.options().db_path);
    const json gen = json::parse(R"({"kind":"generate","spheres":150,"seed":3,
        "target_porosity":0.4,"p0_kPa":200,"numerics":{"inertial_number":0.01,
        "density_scale":100}})");
    REQUIRE(api.handle(post("/api/jobs", {}, gen.dump())).status == 201);
    const std::string path = "/api/jobs/1/snapshot";
    // queued: nothing stored yet, and the answer says why
    const Response early = api.handle(get(path));
    CHECK(early.status == 404);
    CHECK(early.body.find("no stored sample, snapshot or checkpoint") != std::string::npos);
    const auto job = store.claim_next_job("test:1");
    REQUIRE(job);
    REQUIRE(execute_job(store, *job).outcome == Outcome::done);

    const Response r = api.handle(get(path));
    REQUIRE(r.status == 200);
    const json s = json::parse(r.body);
    CHECK(s["spheres"] == 150);
    CHECK(s["position"].size() == 3 * 150);
    CHECK(s["radius"].size() == 150);
    CHECK(s["source"].get<std::string>().find("made by job 1") != std::string::npos);
    const json& c = s["contacts"];
    REQUIRE(c["count"].get<std::size_t>() > 0);
    // Love-Weber over the contacts gives back the consolidation's p0 (within its tolerance)
    const auto& h = s["cell"];
    const double volume = std::abs(h[0].get<double>() * (h[4].get<double>() * h[8].get<double>() -
                                                         h[5].get<double>() * h[7].get<double>()) -
                                   h[1].get<double>() * (h[3].get<double>() * h[8].get<double>() -
                                                         h[5].get<double>() * h[6].get<double>()) +
                                   h[2].get<double>() * (h[3].get<double>() * h[7].get<double>() -
                                                         h[4].get<double>() * h[6].get<double>()));
    double sum = 0;
    for (std::size_t k = 0; k < c["count"].get<std::size_t>(); ++k) {
        const double bx = c["branch"][3 * k], by = c["branch"][3 * k + 1],
                     bz = c["branch"][3 * k + 2];
        sum += c["normal_force_N"][k].get<double>() * std::sqrt(bx * bx + by * by + bz * bz);
    }
    CHECK(sum / (3 * volume) / 1e3 == Approx(200).epsilon(0.05));

    const Response vtu = api.handle(get(path, {{"format", "vtu"}, {"part", "contacts"}}));
    CHECK(vtu.status == 200);
    CHECK(vtu.body.find("<VTKFile type=\"UnstructuredGrid\"") != std::string::npos);
    CHECK(vtu.body.find("NumberOfCells=\"" + std::to_string(c["count"].get<int>()) + "\"") !=
          std::string::npos);
    CHECK(api.handle(get(path, {{"format", "xyz"}})).status == 400);
    CHECK(api.handle(get(path, {{"format", "vtu"}, {"part", "walls"}})).status == 400);
    CHECK(api.handle(get("/api/jobs/9/snapshot")).status == 404);
}

TEST_CASE("a test that made its own sample stores its snapshots: listed, each with its "
          "displacement since the first, its rose of contact normals",
          "[service][api][snapshot]") {
    TempDir dir;
    Api api({.db_path = dir.file("t.db")});
    vsl::db::Store store(api.options().db_path);
    REQUIRE(api.handle(post("/api/jobs", {}, small_spec().dump())).status == 201);
    CHECK(api.handle(get("/api/jobs/1/snapshots")).status == 404); // queued: none yet
    const auto job = store.claim_next_job("test:1");
    REQUIRE(job);
    REQUIRE(execute_job(store, *job).outcome == Outcome::done);
    CHECK(json::parse(api.handle(get("/api/jobs/1")).body)["snapshots"] ==
          store.list_snapshots(1).size());

    const json list = json::parse(api.handle(get("/api/jobs/1/snapshots")).body);
    // the start, default_snapshots along the loading, the end
    const std::size_t n = list["count"];
    CHECK(n == std::size_t(vsl::jobs::default_snapshots) + 2);
    CHECK(std::abs(list["snapshots"][0]["axial_strain"].get<double>()) < 1e-12);
    CHECK(list["snapshots"][n - 1]["end"] == true);
    CHECK(list["snapshots"][n - 1]["axial_strain"].get<double>() >= 0.02);

    auto at = [&](std::size_t k) {
        const Response r = api.handle(get("/api/jobs/1/snapshots/" + std::to_string(k)));
        REQUIRE(r.status == 200);
        return json::parse(r.body);
    };
    auto largest = [](const json& d) {
        double m = 0;
        for (std::size_t k = 0; k < d.size() / 3; ++k)
            m = std::max(m, std::hypot(d[3 * k].get<double>(), d[3 * k + 1].get<double>(),
                                       d[3 * k + 2].get<double>()));
        return m;
    };
    const json first = at(0), last = at(n - 1);
    CHECK(first["spheres"] == 300);
    CHECK(first["displacement_m"].size() == 3 * 300);
    CHECK(largest(first["displacement_m"]) == 0.0);
    // 2 % of a cell some 2.5 mm long: the spheres at its far face moved tens of micrometres
    CHECK(largest(last["displacement_m"]) > 1e-5);
    CHECK(last["spin_rad_s"].size() == 300);
    CHECK(last["source"].get<std::string>().find("end state") != std::string::npos);
    // the latest state (/snapshot) of a finished test is its end, no longer its start
    CHECK(json::parse(api.handle(get("/api/jobs/1/snapshot")).body)["position"] ==
          last["position"]);

    const Response vtu =
        api.handle(get("/api/jobs/1/snapshots/" + std::to_string(n - 1), {{"format", "vtu"}}));
    CHECK(vtu.body.find("Name=\"displacement_m\"") != std::string::npos);
    const json rose = json::parse(
        api.handle(get("/api/jobs/1/snapshots/0/fabric", {{"plane", "xz"}, {"bins", "12"}})).body);
    REQUIRE(rose["count_fraction"].size() == 12);
    double count = 0, force = 0;
    for (std::size_t k = 0; k < 12; ++k) {
        count += rose["count_fraction"][k].get<double>();
        force += rose["force_fraction"][k].get<double>();
    }
    CHECK(count == Approx(1));
    CHECK(force == Approx(1));
    CHECK(rose["contacts"].get<int>() > 300);
    CHECK(rose["fabric"][0].get<double>() + rose["fabric"][4].get<double>() +
              rose["fabric"][8].get<double>() ==
          Approx(1));
    CHECK(api.handle(get("/api/jobs/1/snapshots/0/fabric", {{"plane", "xx"}})).status == 400);
    CHECK(api.handle(get("/api/jobs/1/snapshots/0/fabric", {{"bins", "1"}})).status == 400);
    CHECK(api.handle(get("/api/jobs/1/snapshots/" + std::to_string(n))).status == 404);
    CHECK(api.handle(get("/api/jobs/1/snapshots/0", {{"part", "walls"}})).status == 400);
}

TEST_CASE("a job stopped and resumed stores the snapshots of one uninterrupted run, and a "
          "campaign's test its end state only",
          "[service][snapshot][checkpoint]") {
    TempDir dir;
    vsl::db::Store store(dir.file("t.db"));
    // loaded slowly enough (some 0.3 s) for a stop to land halfway through
    json spec = checkpointed_spec(0.02, 300, 5e-4);
    const auto whole = store.insert_job({.kind = "drained", .spec_json = spec.dump()});
    const auto split = store.insert_job({.kind = "drained", .spec_json = spec.dump()});
    REQUIRE(execute_job(store, *store.claim_next_job("w")).outcome == Outcome::done);
    std::atomic<bool> stop{false};
    ExecuteOptions o;
    o.stop = &stop;
    o.on_progress = [&](const vsl::jobs::Progress& p) {
        if (p.stage == "drained" && p.fraction > 0.5) stop = true; // halfway through the loading
    };
    REQUIRE(execute_job(store, *store.claim_next_job("w"), o).outcome == Outcome::stopped);
    const std::size_t before = store.list_snapshots(split).size();
    REQUIRE(store.requeue_job(split));
    REQUIRE(execute_job(store, *store.claim_next_job("w")).outcome == Outcome::done);
    const auto a = store.list_snapshots(whole), b = store.list_snapshots(split);
    CHECK(before < b.size());
    REQUIRE(a.size() == b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        CHECK(a[k].record == b[k].record);
        CHECK(store.get_snapshot(whole, a[k].record)->data ==
              store.get_snapshot(split, b[k].record)->data);
    }

    const auto campaign = store.insert_campaign({.kind = "sweep"});
    const auto member =
        store.insert_job({.kind = "drained", .spec_json = spec.dump(), .campaign_id = campaign});
    REQUIRE(execute_job(store, *store.claim_next_job("w")).outcome == Outcome::done);
    const auto end_only = store.list_snapshots(member);
    REQUIRE(end_only.size() == 1);
    CHECK(end_only[0].end);
}

TEST_CASE("a reference in % or MPa is stored in fractions and kPa, and says so",
          "[service][api][references]") {
    TempDir dir;
    Api api({.db_path = dir.file("t.db")});
    const Response r = api.handle(post("/api/references", {{"name", "lab"}},
                                       "eps1 [%],q_kPa [MPa],e [-]\n1,0.5,0.7\n2,0.6,0.69\n"));
    REQUIRE(r.status == 201);
    const json info = json::parse(r.body);
    CHECK(info["units"]["eps1"] == "-");
    CHECK(info["units"]["q_kPa"] == "kPa");
    REQUIRE(info["converted"].size() == 2);
    CHECK(info["converted"][0]["from"] == "%");
    const json stored = json::parse(api.handle(get("/api/references/1")).body);
    CHECK(stored["data"][0][1].get<double>() == Approx(0.02));
    CHECK(stored["data"][1][0].get<double>() == Approx(500));
    CHECK(stored["data"][2][0].get<double>() == Approx(0.7));
    // a unit that is no strain: the problem names the column and what is allowed
    const Response bad =
        api.handle(post("/api/references", {{"name", "mm"}}, "eps1 [mm],q_kPa\n1,2\n"));
    CHECK(bad.status == 400);
    CHECK(bad.body.find("column eps1: 'mm' is not a unit of it") != std::string::npos);
}
