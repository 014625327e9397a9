// The stability study in its reduced form: each stiff or extreme case either runs with no NaN
// and a closed energy balance, or stops early with an error naming the cause and the remedy.
#include "fixtures.hpp"

#include "jobs/stability_study.hpp"

using namespace vsl::jobs;

TEST_CASE("stiff and extreme cases run correctly or stop with a clear diagnosis",
          "[jobs][stability]") {
    const auto cases = stability_cases(true);
    REQUIRE(cases.size() == 10);
    for (const auto& c : cases) {
        const StabilityOutcome o = run_stability_case(c);
        INFO(c.name << ": " << c.description << " -> " << to_json(o).dump());
        CHECK(o.as_expected);
        if (c.expected_error.empty()) {
            CHECK(o.stable);
            CHECK(std::abs(o.energy_error) < stability_energy_tolerance);
        } else {
            CHECK_FALSE(o.stable);
            CHECK((o.error.find("reduce") != std::string::npos ||
                   o.error.find("raise") != std::string::npos));
        }
    }
}

TEST_CASE("a run at twice the critical step is stopped, not stored", "[jobs][stability]") {
    auto spec = test::generation(0.38, 0, 300, 300);
    spec["numerics"]["dt_safety"] = 1.0;
    // dt_safety is capped at 1 by validation: a larger step cannot even be asked for.
    spec["numerics"]["dt_safety"] = 2.0;
    const auto problems = validate_spec(spec);
    REQUIRE(problems.size() == 1);
    CHECK(problems[0].field == "numerics.dt_safety");
    CHECK(problems[0].message.find("(0, 1]") != std::string::npos);
}
