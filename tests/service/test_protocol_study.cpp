// The protocol study (issue 20): its grouping on a made-up table (exact means and spreads), and
// the reduced study run end to end by `vsl study protocol`, with one effect that must hold.
#include "service_fixtures.hpp"

#include "jobs/protocol_study.hpp"

#include <cmath>
#include <fstream>

using namespace vsl::service::test;
using nlohmann::json;

TEST_CASE("the protocol study groups its draws by recipe and variant", "[service][protocol]") {
    const json view = {
        {"table",
         {{"columns", {"job_id", "state", "name", "sample.z0", "p_min_kPa", "p0_kPa"}},
          {"rows",
           {{1, "done", "loose / default", 4.0, 50.0, 200.0},
            {2, "done", "loose / default", 5.0, 30.0, 200.0},
            {3, "failed", "loose / default", nullptr, nullptr, nullptr},
            {4, "done", "dense / grading as number passing", 6.0, 300.0, 350.0}}}}}};
    const json s = vsl::jobs::summarise_protocol_study(view);
    REQUIRE(s["groups"].size() == 2);
    const json& loose = s["groups"][0];
    CHECK(loose["recipe"] == "loose");
    CHECK(loose["variant"] == "default");
    CHECK(loose["draws"] == 2);
    CHECK(loose["failed"] == 1);
    CHECK(loose["mean"]["z (2C/N)"].get<double>() == Approx(4.5));
    CHECK(loose["spread"]["z (2C/N)"].get<double>() == Approx(std::sqrt(0.5)));
    CHECK(loose["mean"]["lowest p'/p0"].get<double>() == Approx(0.2));
    CHECK(s["groups"][1]["variant"] == "grading as number passing");
    CHECK(s["groups"][1]["spread"]["z (2C/N)"].get<double>() == 0);
}

TEST_CASE("vsl study protocol runs the reduced study end to end", "[service][protocol][study]") {
    TempDir dir;
    const json view = run_study(dir, "protocol --workers 2 --md study.md");
    CHECK(view["kind"] == "sweep");
    CHECK(view["state"] == "done");
    const json& groups = view["protocol"]["groups"];
    REQUIRE(groups.size() == 4); // {dense, loose} x {default, grading as number passing}
    std::map<std::string, json> by;
    for (const json& g : groups) {
        CHECK(g["draws"] == 2);
        for (const char* m : {"n0", "z (2C/N)", "zm (Thornton)", "rattlers", "single contact",
                              "strong contacts", "fabric anisotropy", "lowest p'/p0"})
            CHECK(g["mean"].contains(m));
        by[g["recipe"].get<std::string>() + "/" + g["variant"].get<std::string>()] = g;
    }
    // The measured effect: drawn by number, the curve gives fewer small spheres, and fewer of
    // them are left without a contact (the 2000-sphere measurement: 2C/N 2.8 -> 4.1).
    for (const char* recipe : {"dense", "loose"}) {
        const json& mass = by[std::string(recipe) + "/default"];
        const json& number = by[std::string(recipe) + "/grading as number passing"];
        INFO(recipe << ": " << mass.dump() << " against " << number.dump());
        CHECK(number["mean"]["rattlers"].get<double>() < mass["mean"]["rattlers"].get<double>());
        CHECK(number["mean"]["z (2C/N)"].get<double>() > mass["mean"]["z (2C/N)"].get<double>());
    }
    std::ifstream md(dir.file("study.md"));
    const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
    CHECK(text.find("| dense | grading as number passing | 2 |") != std::string::npos);
}
