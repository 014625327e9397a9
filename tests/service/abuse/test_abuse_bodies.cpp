// The bodies of issue 22's probes against the real `vsl serve`: each gets a 4xx in the one error
// shape naming what is wrong, and the server still answers /api/health within 300 MB of its
// start.
#include "abuse/abuse_fixtures.hpp"

#include "analysis/reference_csv.hpp"
#include "jobs/json_text.hpp"
#include "jobs/spec.hpp"

#include <catch2/catch.hpp>

using namespace vsl::service::test;
using nlohmann::json;

namespace {

/// The problems' fields of an error answer.
std::vector<std::string> fields_of(const Reply& r) {
    std::vector<std::string> f;
    for (const auto& p : r.body.at("error").at("problems")) f.push_back(p.at("field"));
    return f;
}

bool names_field(const Reply& r, const std::string& field) {
    for (const auto& f : fields_of(r))
        if (f == field) return true;
    return false;
}

/// A packing text: the unit cell and `spheres` lines of "x y z r".
std::string packing(const std::vector<std::string>& spheres) {
    std::string p = "1 0 0 0 1 0 0 0 1\n";
    for (const auto& s : spheres) p += s + "\n";
    return p;
}

json packing_spec(const std::string& text) {
    return {{"kind", "drained"}, {"sample", {{"packing", text}}}};
}

} // namespace

TEST_CASE("a body nested 100 000 levels is a 400, on every route that reads JSON",
          "[abuse][service]") {
    ServeProcess serve;
    Client c = serve.client();
    const std::string deep = deep_json(100000);
    for (const std::string path :
         {"/api/jobs", "/api/jobs?dry_run=true", "/api/campaigns", "/api/campaigns?dry_run=true"}) {
        INFO(path);
        const Reply r = c.post(path, deep);
        CHECK(r.status == 400);
        check_error_shape(r.body, "invalid_json");
        CHECK(r.text.find("64") != std::string::npos); // the limit is named
    }
    serve.check_still_well();
}

TEST_CASE("vsl validate of a file nested 100 000 levels reports it and exits 2",
          "[abuse][service]") {
    TempDir dir;
    std::ofstream(dir.file("deep.json")) << deep_json(100000);
    const Run r = run_vsl(dir, "validate deep.json");
    CHECK(r.code == 2); // an invalid spec, as for any other (a crash would read -1)
    CHECK(r.err.find("nested") != std::string::npos);
}

TEST_CASE("the JSON reader measures nesting outside strings only", "[abuse][service]") {
    CHECK(vsl::jobs::json_nesting_depth(R"({"a":[1,{"b":2}]})") == 3);
    CHECK(vsl::jobs::json_nesting_depth(R"({"a":"[[[[{{{{\"]]"})") == 1);
    CHECK_NOTHROW(vsl::jobs::parse_json_text(deep_json(64)));
    CHECK_THROWS_AS(vsl::jobs::parse_json_text(deep_json(65)), vsl::jobs::JsonTextError);
}

TEST_CASE("a number past double's range (1e400) is a 400, not a 500", "[abuse][service]") {
    ServeProcess serve;
    Client c = serve.client();
    json spec = small_spec();
    std::string text = spec.dump();
    text.replace(text.find("0.02"), 4, "1e400");
    const Reply r = c.post("/api/jobs", text);
    CHECK(r.status == 400);
    check_error_shape(r.body, "invalid_json");
    serve.check_still_well();
}

TEST_CASE("a job name of 10 MB is refused, naming the field and its limit", "[abuse][service]") {
    ServeProcess serve;
    Client c = serve.client();
    json spec = small_spec();
    spec["name"] = std::string(10 << 20, 'n');
    const Reply r = c.post("/api/jobs", spec.dump());
    CHECK(r.status == 400);
    check_error_shape(r.body, "invalid_spec");
    CHECK(names_field(r, "name"));
    CHECK(r.text.size() < 4096); // the answer does not echo the name
    CHECK(c.get("/api/jobs").body.at("total") == 0);
    serve.check_still_well();
}

TEST_CASE("a reference CSV of 1 000 000 columns is refused, and memory stays bounded",
          "[abuse][service]") {
    ServeProcess serve;
    Client c = serve.client();
    std::string csv;
    for (int i = 0; i < 1000000; ++i) csv += (i ? ",c" : "c") + std::to_string(i);
    csv += "\n1\n";
    const Reply r = c.post("/api/references?name=wide", csv, "text/csv");
    CHECK(r.status == 400);
    check_error_shape(r.body, "invalid_csv");
    CHECK(r.text.find(std::to_string(vsl::analysis::max_csv_columns)) != std::string::npos);
    const Reply list = c.get("/api/references");
    CHECK(list.status == 200);
    CHECK(list.text.size() < 4096);
    serve.check_still_well();
}

TEST_CASE("a packing sample is parsed and checked at submission and in dry_run",
          "[abuse][service]") {
    ServeProcess serve;
    Client c = serve.client();
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"garbage", "this is not a packing\x01\x02"},
        {"negative radius", packing({"0.5 0.5 0.5 -0.1"})},
        {"NaN radius", packing({"0.5 0.5 0.5 nan"})},
        {"NaN position", packing({"nan 0.5 0.5 0.1"})},
        {"outside the cell", packing({"5 0.5 0.5 0.1"})},
        {"wider than the cell", packing({"0.5 0.5 0.5 0.7"})},
    };
    for (const auto& [what, text] : bad) {
        for (const std::string path : {"/api/jobs", "/api/jobs?dry_run=true"}) {
            INFO(what << " " << path);
            const Reply r = c.post(path, packing_spec(text).dump());
            CHECK(r.status == 400);
            check_error_shape(r.body, "invalid_spec");
            CHECK(names_field(r, "sample.packing"));
        }
    }
    const Reply good = c.post("/api/jobs?dry_run=true",
                              packing_spec(packing({"0.5 0.5 0.5 0.1", "0.1 0.2 0.3 0.1"})).dump());
    CHECK(good.status == 200);
    CHECK(c.get("/api/jobs").body.at("total") == 0);
    serve.check_still_well();
}

TEST_CASE("a packing of 300 000 spheres is refused: max_spheres holds for imports too",
          "[abuse][service]") {
    ServeProcess serve;
    Client c = serve.client();
    std::vector<std::string> spheres;
    for (int i = 0; i < 300000; ++i)
        spheres.push_back(std::to_string((i % 97) / 97.0) + " " + std::to_string((i % 89) / 89.0) +
                          " " + std::to_string((i % 83) / 83.0) + " 0.001");
    const Reply r = c.post("/api/jobs", packing_spec(packing(spheres)).dump());
    CHECK(r.status == 400);
    check_error_shape(r.body, "invalid_spec");
    CHECK(r.text.find(std::to_string(vsl::jobs::max_spheres)) != std::string::npos);
    CHECK(c.get("/api/jobs").body.at("total") == 0);
    serve.check_still_well();
}

TEST_CASE("rates that would never end a job are refused, and every job has a step budget",
          "[abuse][service]") {
    ServeProcess serve;
    Client c = serve.client();
    const std::vector<std::pair<std::string, json>> bad = {
        {"numerics.strain_rate", {{"numerics", {{"strain_rate", 1e-300}}}}},
        {"numerics.inertial_number", {{"numerics", {{"inertial_number", 1e-300}}}}},
        {"numerics.max_steps", {{"numerics", {{"max_steps", 0}}}}},
    };
    for (const auto& [field, patch] : bad) {
        INFO(field);
        json spec = small_spec();
        spec.merge_patch(patch);
        const Reply r = c.post("/api/jobs", spec.dump());
        CHECK(r.status == 400);
        check_error_shape(r.body, "invalid_spec");
        CHECK(names_field(r, field));
    }
    json cyclic = {{"kind", "cyclic_undrained"},
                   {"sample", small_spec()["sample"]},
                   {"cyclic_stress_ratio", 0.1},
                   {"q_rate_kPa_s", 1e-300}};
    const Reply r = c.post("/api/jobs", cyclic.dump());
    CHECK(r.status == 400);
    CHECK(names_field(r, "q_rate_kPa_s"));
    const Reply ok = c.post("/api/jobs?dry_run=true", small_spec().dump());
    REQUIRE(ok.status == 200);
    CHECK(ok.body["spec"]["numerics"]["max_steps"] == json(vsl::jobs::Numerics{}.max_steps));
    serve.check_still_well();
}
