// Campaign planning (expansion, every problem under the campaign's own field names) and the
// liquefaction-curve summary on made-up results (capped runs, regression).
#include "jobs/campaign.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace vsl::jobs;
using nlohmann::json;

namespace {

json liquefaction_spec() {
    return json::parse(R"({"kind":"liquefaction_curve","name":"loose",
        "sample":{"generate":{"spheres":300,"target_porosity":0.46,"adhesion_kPa":3000}},
        "test":{"numerics":{"inertial_number":0.005}},
        "amplitudes":[0.1,0.15,0.2],"seeds":[1,2],"max_cycles":30})");
}

CampaignPlan plan_ok(const json& spec) {
    std::vector<Problem> problems;
    CampaignPlan plan = plan_campaign(spec, problems);
    for (const auto& p : problems) FAIL(p.field << ": " << p.message);
    return plan;
}

bool names(const std::vector<Problem>& problems, const std::string& field,
           const std::string& words) {
    for (const auto& p : problems)
        if (p.field == field && p.message.find(words) != std::string::npos) return true;
    return false;
}

std::vector<Problem> problems_of(const json& spec) {
    std::vector<Problem> problems;
    plan_campaign(spec, problems);
    return problems;
}

} // namespace

TEST_CASE("a liquefaction curve is one generation per seed and one test per amplitude on it",
          "[jobs][campaign]") {
    const CampaignPlan plan = plan_ok(liquefaction_spec());
    CHECK(plan.kind == CampaignKind::liquefaction_curve);
    REQUIRE(plan.jobs.size() == 8); // 2 x (1 generation + 3 tests)
    for (std::size_t seed = 0; seed < 2; ++seed) {
        const PlannedJob& gen = plan.jobs[seed * 4];
        CHECK(gen.spec["kind"] == "generate");
        CHECK(gen.spec["seed"] == int(seed) + 1);
        CHECK_FALSE(gen.sample_of);
        for (std::size_t k = 0; k < 3; ++k) {
            const PlannedJob& t = plan.jobs[seed * 4 + 1 + k];
            CHECK(t.spec["kind"] == "cyclic_undrained");
            REQUIRE(t.sample_of);
            CHECK(*t.sample_of == seed * 4);
            CHECK(t.spec["cyclic_stress_ratio"] == plan.canonical["amplitudes"][k]);
            CHECK(t.spec["max_cycles"] == 30);
            CHECK(t.spec["numerics"]["inertial_number"] == 0.005);
            CHECK(t.tags["seed"] == int(seed) + 1);
        }
    }
    // Planning is a pure function of the spec: what the store re-plans matches what was queued.
    const CampaignPlan again = plan_ok(plan.canonical);
    REQUIRE(again.jobs.size() == plan.jobs.size());
    for (std::size_t i = 0; i < plan.jobs.size(); ++i)
        CHECK(again.jobs[i].spec == plan.jobs[i].spec);
}

TEST_CASE("a stored sample gives one test per amplitude and takes no seeds", "[jobs][campaign]") {
    json spec = liquefaction_spec();
    spec["sample"] = {{"id", 7}};
    spec.erase("seeds");
    const CampaignPlan plan = plan_ok(spec);
    REQUIRE(plan.jobs.size() == 3);
    CHECK(plan.jobs[0].spec["sample"] == json{{"id", 7}});
    spec["seeds"] = {1, 2};
    CHECK(names(problems_of(spec), "seeds", "one seed"));
}

TEST_CASE("campaign problems name the campaign's fields", "[jobs][campaign]") {
    json bad = liquefaction_spec();
    bad["amplitudes"] = {0.1, -0.2, 0.1};
    bad["test"]["q_cyc_kPa"] = 60;
    bad["test"]["numerics"]["damping"] = 2;
    bad["sample"]["generate"]["spheres"] = 3;
    bad["max_cycles"] = 0;
    bad["colour"] = "red";
    const auto p = problems_of(bad);
    CHECK(names(p, "amplitudes[1]", "(0, 5]"));
    CHECK(names(p, "", "amplitudes[2] repeats"));
    CHECK(names(p, "test.q_cyc_kPa", "set by the campaign"));
    CHECK(names(p, "max_cycles", "[1, 1000000]"));
    CHECK(names(p, "colour", "unknown field"));
    bad = liquefaction_spec();
    bad["test"]["numerics"]["damping"] = 2;
    bad["sample"]["generate"]["spheres"] = 3;
    const auto q = problems_of(bad);
    CHECK(names(q, "test.numerics.damping", "[0, 1"));
    CHECK(names(q, "sample.generate.spheres", "got 3"));
    CHECK(q.size() == 2); // each problem once, not once per job
    CHECK(names(problems_of({{"kind", "curve"}}), "kind", "liquefaction_curve, sweep"));
}

TEST_CASE("a sweep is the base spec with each row's overrides", "[jobs][campaign]") {
    json spec = {
        {"kind", "sweep"},
        {"base", json::parse(R"({"kind":"drained","sample":{"id":3},
                                          "axial_strain_max":0.05})")},
        {"rows",
         {{{"contact.mu_max", 0.4}}, {{"contact.mu_max", 0.6}, {"numerics.damping", 0.1}}}}};
    const CampaignPlan plan = plan_ok(spec);
    REQUIRE(plan.jobs.size() == 2);
    CHECK(plan.jobs[0].spec["contact"]["mu_max"] == 0.4);
    CHECK(plan.jobs[1].spec["numerics"]["damping"] == 0.1);
    CHECK(plan.jobs[1].spec["axial_strain_max"] == 0.05);
    spec["rows"][1]["contact.mu_max"] = -1;
    spec["rows"].push_back({{"kind", "undrained"}});
    spec["base"]["numerics"] = {{"threads", 0}};
    const auto p = problems_of(spec);
    CHECK(names(p, "rows[1].contact.mu_max", "got -1"));
    CHECK(names(p, "rows[2].kind", "dotted path"));
    CHECK(names(p, "base.numerics.threads", "got 0"));
}

TEST_CASE("the liquefaction summary: N per run, capped runs apart, regression on log10 N",
          "[jobs][campaign]") {
    const CampaignPlan plan = plan_ok(liquefaction_spec());
    // Made-up results on the line a = 0.3 - 0.05 log10 N, one capped run and one failure.
    std::vector<CampaignRun> runs;
    std::size_t t = 0;
    for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
        CampaignRun r{std::int64_t(i + 1), "done", json::object(), std::nullopt};
        if (plan.jobs[i].tags.contains("amplitude")) {
            const double a = plan.jobs[i].tags["amplitude"].get<double>();
            const double cycles = std::pow(10.0, (0.3 - a) / 0.05);
            const std::size_t k = t++;
            if (k == 3) {
                r.summary = {{"liquefied", false}, {"N_liq", nullptr}, {"cycles_run", 30}};
            } else if (k == 5) {
                r.state = "failed";
                r.summary = nullptr;
                r.error = "energy balance broke";
            } else {
                r.summary = {{"liquefied", true}, {"N_liq", std::round(cycles)}};
            }
        }
        runs.push_back(r);
    }
    const json s = summarise_campaign(plan, runs);
    const json& liq = s["liquefaction"];
    REQUIRE(liq["runs"].size() == 6);
    CHECK(liq["runs"][3]["N_liq"].is_null());
    CHECK(liq["runs"][3]["liquefied"] == false);
    CHECK(liq["runs"][5]["state"] == "failed");
    CHECK(liq["runs"][5]["error"] == "energy balance broke");
    CHECK(liq["per_amplitude"][0]["no_liquefaction"] == 1);
    CHECK(liq["per_amplitude"][0]["liquefied"] == 1);
    CHECK(liq["per_amplitude"][2]["failed"] == 1);
    const json& reg = liq["regression"];
    REQUIRE(reg.is_object());
    CHECK(reg["points"] == 4); // the capped run and the failed one are left out
    CHECK(reg["slope"].get<double>() == Approx(-0.05).epsilon(0.02));
    CHECK(reg["intercept"].get<double>() == Approx(0.3).epsilon(0.02));
    CHECK(s["table"]["rows"].size() == 6);
    CHECK(s["table"]["rows"][3][5] == "no liquefaction in 30 cycles");
}

TEST_CASE("fit_line is exact on a line and refuses a single abscissa", "[jobs][campaign]") {
    const auto f = fit_line({0, 1, 2}, {1, 3, 5});
    REQUIRE(f);
    CHECK(f->slope == Approx(2));
    CHECK(f->intercept == Approx(1));
    CHECK(f->r2 == Approx(1));
    CHECK_FALSE(fit_line({1, 1}, {2, 3}));
    CHECK_FALSE(fit_line({1}, {2}));
}
