// The progress of a test that makes its own sample (issue 38): shared between the generation
// and the loading by their steps, so that the bar rises with the work, and never goes back.
#include "fixtures.hpp"
#include "jobs/progress_share.hpp"

using namespace vsl::jobs;
using namespace vsl::jobs::test;

namespace {

nlohmann::json embedded_drained() {
    nlohmann::json g = generation(0.37, 0);
    g.erase("kind");
    return {{"kind", "drained"},
            {"p0_kPa", 300},
            {"axial_strain_max", 0.02},
            {"sample", {{"generate", g}}},
            {"numerics", {{"inertial_number", 0.002}, {"records", 40}}}};
}

bool in_generation(const std::string& stage) {
    return stage == "cloud" || stage.rfind("generation", 0) == 0;
}

} // namespace

TEST_CASE("a test's strain budget and its steps per generation step follow its spec",
          "[jobs][progress]") {
    const JobSpec spec = parse_ok(embedded_drained());
    CHECK(strain_budget(*spec.test) == 0.02);
    const auto ratio = test_steps_per_generation_step(*spec.test, 0.7);
    REQUIRE(ratio);
    auto slower = embedded_drained();
    slower["numerics"]["inertial_number"] = 0.0002;
    CHECK(*test_steps_per_generation_step(*parse_ok(slower).test, 0.7) == Approx(10 * *ratio));
    auto cyclic = embedded_drained();
    cyclic["kind"] = "cyclic_undrained";
    cyclic.erase("axial_strain_max");
    cyclic["q_cyc_kPa"] = 40;
    cyclic["max_cycles"] = 10;
    CHECK(strain_budget(*parse_ok(cyclic).test) == Approx(0.08));
    cyclic["q_rate_kPa_s"] = 1000;
    CHECK_FALSE(test_steps_per_generation_step(*parse_ok(cyclic).test, 0.7));
    // measured: the steps per progress take over from the prior as the path goes
    CHECK(embedded_test_fraction(900, 0, 0, 0.1, 0.3) == Approx(900.0 / 990));
    CHECK(embedded_test_fraction(900, 100, 0.5, 0.1, 0.3) == Approx(1000.0 / 1100));
    CHECK(embedded_test_fraction(900, 100, 0, std::nullopt, 0.3) == Approx(1000.0 / 3000));
}

TEST_CASE("the progress of a test that makes its sample rises with its steps", "[jobs][progress]") {
    std::vector<Progress> seen;
    JobHooks hooks;
    hooks.progress = [&](const Progress& p) { seen.push_back(p); };
    const JobOutput o = run(embedded_drained(), hooks);
    // The generation's share of the steps, as they came out.
    const double made = o.summary["sample"]["steps"].get<double>();
    const double own = o.summary["steps"].get<double>();
    const double share = made / (made + own);
    INFO("generation steps " << made << ", test steps " << own << ", share " << share);
    REQUIRE(seen.size() >= 10);
    double at_switch = -1, largest_rise = 0;
    for (std::size_t i = 1; i < seen.size(); ++i) {
        CHECK(seen[i].fraction >= seen[i - 1].fraction);
        largest_rise = std::max(largest_rise, seen[i].fraction - seen[i - 1].fraction);
        if (at_switch < 0 && in_generation(seen[i - 1].stage) && !in_generation(seen[i].stage))
            at_switch = seen[i].fraction;
    }
    INFO("fraction when the generation ended " << at_switch << ", largest rise " << largest_rise);
    CHECK(share > 0.5); // the generation is most of this job: a fixed 0.3 would sit low
    CHECK(at_switch == Approx(share).margin(0.1));
    CHECK(largest_rise < 0.25);
}
