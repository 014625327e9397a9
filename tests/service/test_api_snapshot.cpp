// The routes of issue 23: a job's sample in 3D (GET /api/jobs/{id}/snapshot, JSON and .vtu) and
// references converted to the series' units on upload.
#include "service_fixtures.hpp"

#include "service/queue/execution.hpp"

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
    CHECK(early.body.find("no stored sample or checkpoint") != std::string::npos);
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
