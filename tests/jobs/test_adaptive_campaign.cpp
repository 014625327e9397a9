// Adaptive campaigns replayed over made-up results: initial-state targeting on a monotone map
// n_t -> n0 (and sigma_A -> z0), a calibration's NLopt search on an objective with a known
// minimum, the staged order of section 4.2, the checks that name fields, and a replay that meets
// jobs it did not plan. No DEM runs here: each "job" is answered by a formula.
#include "jobs/adaptive_campaign.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <set>

using namespace vsl::jobs;
using nlohmann::json;

namespace {

CampaignPlan plan_ok(const json& spec) {
    std::vector<Problem> problems;
    CampaignPlan plan = plan_campaign(spec, problems);
    for (const auto& p : problems) FAIL(p.field << ": " << p.message);
    return plan;
}

bool names(const json& spec, const std::string& field, const std::string& words) {
    std::vector<Problem> problems;
    plan_campaign(spec, problems);
    for (const auto& p : problems)
        if (p.field == field && p.message.find(words) != std::string::npos) return true;
    for (const auto& p : problems) UNSCOPED_INFO(p.field << ": " << p.message);
    return false;
}

/// Runs the campaign to its end: each batch "runs" through `answer` (job spec -> summary).
template <class Answer>
AdaptiveState run_all(const CampaignPlan& plan, Answer answer, const ErrorsOf& errors_of,
                      std::vector<std::size_t>& batch_sizes, std::vector<CampaignRun>& runs) {
    std::vector<PlannedJob> next = plan.jobs;
    AdaptiveState s;
    for (int guard = 0; guard < 200 && !next.empty(); ++guard) {
        batch_sizes.push_back(next.size());
        for (const PlannedJob& pj : next)
            runs.push_back({std::int64_t(runs.size() + 1), "done", answer(pj.spec), std::nullopt,
                            1.0, double(runs.size()), pj.spec["name"].get<std::string>()});
        s = replay_campaign(plan, runs, errors_of);
        REQUIRE(s.problem.empty());
        next = s.next;
    }
    return s;
}

json target_spec(double nt_start) {
    return {{"kind", "sample_target"},
            {"name", "dense"},
            {"generate", {{"spheres", 300}, {"p0_kPa", 300}, {"target_porosity", nt_start}}},
            {"target", {{"n0", 0.369}, {"n0_tolerance", 0.003}}},
            {"draws", 2}};
}

/// n0 of a made-up generation: monotone in n_t, a little scatter per seed.
double fake_n0(const json& gen) {
    return 0.8 * gen["target_porosity"].get<double>() + 0.085 +
           (gen["seed"].get<int>() % 2 ? 0.0008 : -0.0008);
}

} // namespace

TEST_CASE("sample_target reaches n0 by secant rounds on a monotone map", "[jobs][adaptive]") {
    const CampaignPlan plan = plan_ok(target_spec(0.42));
    REQUIRE(is_adaptive(plan.kind));
    REQUIRE(plan.jobs.size() == 4); // the guess and a neighbour, 2 draws each
    std::set<std::string> job_names;
    for (const auto& pj : plan.jobs) job_names.insert(pj.spec["name"].get<std::string>());
    CHECK(job_names.size() == 4);
    std::vector<std::size_t> sizes;
    std::vector<CampaignRun> runs;
    const AdaptiveState s = run_all(
        plan,
        [](const json& g) {
            return json{{"n0", fake_n0(g)}, {"z0", 4.2}};
        },
        nullptr, sizes, runs);
    REQUIRE(s.finished);
    const json& r = s.report["sample_target"];
    INFO(r.dump(1));
    CHECK(r["reached"] == true);
    CHECK(std::abs(r["best"]["n0_mean"].get<double>() - 0.369) <= 0.003);
    CHECK(std::abs(r["best"]["target_porosity"].get<double>() - 0.355) < 0.005);
    CHECK(sizes.size() <= 3);
    for (std::size_t n : sizes) CHECK(n == 4);
    CHECK(s.report["table"]["rows"].size() == 2 * sizes.size());
    // The same results replay to the same state: the campaign resumes from the store.
    CHECK(replay_campaign(plan, runs, nullptr).report == s.report);
}

TEST_CASE("sample_target with a connectivity target moves n_t and sigma_A together",
          "[jobs][adaptive]") {
    json spec = target_spec(0.40);
    spec["generate"]["adhesion_kPa"] = 500;
    spec["target"]["z0"] = 4.5;
    spec["target"]["z_tolerance"] = 0.05;
    const CampaignPlan plan = plan_ok(spec);
    REQUIRE(plan.jobs.size() == 6); // guess, n_t neighbour, sigma_A neighbour
    std::vector<std::size_t> sizes;
    std::vector<CampaignRun> runs;
    const AdaptiveState s = run_all(
        plan,
        [](const json& g) {
            const double nt = g["target_porosity"], a = g["adhesion_kPa"];
            // adhesion raises z and loosens a little: a coupled, monotone map
            return json{{"n0", 0.8 * nt + 0.085 + 2e-6 * a},
                        {"z0", 4.0 + 2e-4 * a - 3 * (nt - 0.36)}};
        },
        nullptr, sizes, runs);
    const json& r = s.report["sample_target"];
    INFO(r.dump(1));
    REQUIRE(r["reached"] == true);
    CHECK(std::abs(r["best"]["n0_mean"].get<double>() - 0.369) <= 0.003);
    CHECK(std::abs(r["best"]["z0_mean"].get<double>() - 4.5) <= 0.05);
}

namespace {

json calibration_spec(const json& parameters, long long budget) {
    return {{"kind", "calibration"},
            {"name", "synthetic"},
            {"states", {{"dense", {{"spheres", 300}, {"target_porosity", 0.37}}}}},
            {"references", {{{"id", 7}, {"state", "dense"}, {"p0_kPa", 300}}}},
            {"test", {{"axial_strain_max", 0.05}}},
            {"parameters", parameters},
            {"budget", budget},
            {"batch", 2}};
}

double param(const PlannedJob& pj, const char* name) {
    return pj.spec["sample"]["generate"]["contact"].value(name, 0.0);
}

/// Errors with known minima: the residual strength sees only eta_r (section 4.2 step 1), the
/// whole curves see mu_min and mu_max too.
json fake_errors(const CampaignRun&, const PlannedJob& pj) {
    const double de = param(pj, "eta_r") - 0.25, d1 = param(pj, "mu_min") - 0.35,
                 d2 = param(pj, "mu_max") - 1.22;
    return {{"q", std::hypot(de, d1, d2)},
            {"ev", std::hypot(d1, 0.5 * d2)},
            {"q_end", std::abs(de)},
            {"q_start", std::abs(d1)}};
}

} // namespace

TEST_CASE("a calibration's NLopt optimisers approach a known parameter, a batch at a time",
          "[jobs][adaptive]") {
    const CampaignPlan plan =
        plan_ok(calibration_spec({{"eta_r", {{"min", 0.02}, {"max", 1.0}, {"start", 0.8}}}}, 16));
    REQUIRE(plan.jobs.size() == 2); // two optimisers' first points, one reference, one draw
    CHECK(param(plan.jobs[0], "eta_r") == 0.8);
    CHECK(param(plan.jobs[1], "eta_r") != 0.8); // the second starts elsewhere
    std::vector<std::size_t> sizes;
    std::vector<CampaignRun> runs;
    const AdaptiveState s = run_all(
        plan, [](const json&) { return json::object(); }, fake_errors, sizes, runs);
    REQUIRE(s.finished);
    const json& c = s.report["calibration"];
    INFO(c["best"].dump(1));
    CHECK(c["evaluations_run"].get<std::size_t>() <= 16);
    for (std::size_t n : sizes) CHECK(n <= 2);
    CHECK(std::abs(c["best"]["parameters"]["eta_r"].get<double>() - 0.25) < 0.025);
    // the best so far never rises, and ends well below the first evaluation's objective
    const json& rows = c["progress"]["rows"];
    for (std::size_t i = 1; i < rows.size(); ++i) CHECK(rows[i][2] <= rows[i - 1][2]);
    CHECK(rows.back()[2].get<double>() < 0.1 * rows[0][1].get<double>());
    CHECK(s.report["table"]["rows"].size() == rows.size());
    CHECK(c["best"]["uncertainty"]["eta_r"]["accepted_min"].get<double>() <= 0.25 + 0.025);
    // one batch per queued round, in order, with the evaluations and jobs that ran in it
    const json& batches = c["batches"];
    REQUIRE(batches.size() == sizes.size());
    std::size_t evaluations = 0;
    for (std::size_t b = 0; b < batches.size(); ++b) {
        CHECK(batches[b]["batch"] == b);
        CHECK(batches[b]["jobs"] == sizes[b]);
        evaluations += batches[b]["evaluations"].get<std::size_t>();
        if (b > 0) CHECK(batches[b]["best_overall"] <= batches[b - 1]["best_overall"]);
    }
    CHECK(evaluations == c["evaluations_run"].get<std::size_t>());
    CHECK(c["evaluations"].back()["batch"] == batches.size() - 1);
}

TEST_CASE("a staged calibration fits eta_r first, then mu_min and mu_max", "[jobs][adaptive]") {
    const CampaignPlan plan = plan_ok(calibration_spec(
        {{"mu_min", {{"start", 0.2}}}, {"mu_max", {{"start", 0.8}}}, {"eta_r", {{"start", 0.5}}}},
        30));
    std::vector<std::size_t> sizes;
    std::vector<CampaignRun> runs;
    const AdaptiveState s = run_all(
        plan, [](const json&) { return json::object(); }, fake_errors, sizes, runs);
    REQUIRE(s.finished);
    const json& c = s.report["calibration"];
    INFO(c["best"].dump(1));
    // two passes over the two stages the parameters fill (no state parameter: no connectivity)
    REQUIRE(c["stages"].size() == 4);
    CHECK(c["stages"][0]["name"] == "critical_state");
    CHECK(c["stages"][3]["name"] == "peak_dilatancy.2");
    // step 1 with a constant mu while mu is unfitted: only the first pass's critical state
    CHECK(c["stages"][0]["constant_mu"] == 0.5);
    CHECK(c["stages"][2]["constant_mu"].is_null());
    CHECK(s.jobs.front().spec["sample"]["generate"]["contact"]["constant_mu"] == 0.5);
    CHECK(c["stages"][0]["budget"] == 5); // split by dimension: 1 of 6
    std::vector<std::string> order;
    for (const PlannedJob& pj : s.jobs)
        if (order.empty() || order.back() != pj.tags["stage"]) order.push_back(pj.tags["stage"]);
    CHECK(order == std::vector<std::string>{"critical_state", "peak_dilatancy", "critical_state.2",
                                            "peak_dilatancy.2"});
    CHECK(std::abs(c["best"]["parameters"]["eta_r"].get<double>() - 0.25) < 0.03);
    CHECK(std::abs(c["best"]["parameters"]["mu_min"].get<double>() - 0.35) < 0.1);
}

TEST_CASE("calibration and sample_target problems name their fields", "[jobs][adaptive]") {
    const json eta = {{"eta_r", {{"min", 0.02}, {"max", 1.0}}}};
    CHECK(names(calibration_spec(eta, 0), "budget", "[1, 10000]"));
    CHECK(names(calibration_spec({{"eta_r", {{"min", 0.5}, {"max", 0.3}}}}, 5),
                "parameters.eta_r.min", "cross"));
    CHECK(names(calibration_spec({{"mu_min", {{"min", 2.0}, {"max", 2.5}}},
                                  {"mu_max", {{"min", 0.5}, {"max", 1.5}}}},
                                 5),
                "parameters.mu_min", "above"));
    CHECK(names(calibration_spec({{"alpha_r", json::object()}}, 5), "parameters.alpha_r",
                "not a parameter"));
    json bad_ref = calibration_spec(eta, 5);
    bad_ref["references"][0]["state"] = "loose";
    CHECK(names(bad_ref, "references[0].state", "keys of states"));
    json bad_test = calibration_spec(eta, 5);
    bad_test["test"]["kind"] = "undrained";
    CHECK(names(bad_test, "test.kind", "set by the calibration"));
    CHECK(names(calibration_spec({{"eta_r", json::object()}, {"mu_max", json::object()}}, 1),
                "budget", "each of the 4 stages"));

    json bad_state = calibration_spec(eta, 5);
    bad_state["states"]["dense"] = 3;
    CHECK(names(bad_state, "states.dense", "generation spec"));

    json no_target = target_spec(0.4);
    no_target["target"].erase("n0");
    CHECK(names(no_target, "target.n0", "required"));
    json outside = target_spec(0.4);
    outside["bounds"] = {{"target_porosity", {0.3, 0.35}}};
    CHECK(names(outside, "generate.target_porosity", "bounds.target_porosity"));
    json crossing = target_spec(0.4);
    crossing["bounds"] = {{"adhesion_kPa", {10, 5}}};
    CHECK(names(crossing, "bounds.adhesion_kPa", "min < max"));
}

TEST_CASE("a replay that meets jobs it did not plan says so", "[jobs][adaptive]") {
    const CampaignPlan plan = plan_ok(target_spec(0.4));
    std::vector<CampaignRun> runs;
    for (const auto& pj : plan.jobs)
        runs.push_back({std::int64_t(runs.size() + 1),
                        "done",
                        {{"n0", 0.4}},
                        std::nullopt,
                        1,
                        1,
                        pj.spec["name"].get<std::string>()});
    runs[1].name = "something else";
    CHECK(replay_campaign(plan, runs, nullptr).problem.find("something else") != std::string::npos);
    runs[1].name = plan.jobs[1].spec["name"].get<std::string>();
    runs.pop_back();
    CHECK(replay_campaign(plan, runs, nullptr).problem.find("part of round 0") !=
          std::string::npos);
    runs[0].state = "running";
    runs.push_back(runs.back());
    runs.back().name = plan.jobs[3].spec["name"].get<std::string>();
    CHECK(replay_campaign(plan, runs, nullptr).waiting);
}
