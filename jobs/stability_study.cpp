#include "jobs/stability_study.hpp"

#include "engine/checkpoint.hpp"
#include "engine/measure.hpp"
#include "engine/stable_step.hpp"
#include "jobs/job_context.hpp"
#include "jobs/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace vsl::jobs {

namespace {

nlohmann::json base_spec(bool reduced) {
    const int spheres = reduced ? 300 : 2000;
    return {{"kind", "drained"},
            {"sample",
             {{"generate",
               {{"spheres", spheres},
                {"seed", 1},
                {"target_porosity", 0.38},
                {"p0_kPa", 300},
                {"numerics", {{"inertial_number", 0.01}, {"density_scale", 100}}}}}}},
            {"axial_strain_max", reduced ? 0.005 : 0.05},
            {"numerics", {{"inertial_number", 0.005}, {"records", 20}}}};
}

/// A case's spec, parsed; its first problem as a JobError (the cases are ours, so one is a bug).
JobSpec parsed_case(const StabilityCase& c) {
    std::vector<Problem> problems;
    JobSpec spec = parse_spec(c.spec, problems);
    if (!problems.empty())
        throw JobError("invalid spec: " + problems[0].field + " " + problems[0].message);
    return spec;
}

} // namespace

std::vector<StabilityCase> stability_cases(bool reduced) {
    std::vector<StabilityCase> cases;
    auto add = [&](std::string name, std::string what, auto&& edit, std::string expected = {}) {
        nlohmann::json spec = base_spec(reduced);
        edit(spec);
        cases.push_back({std::move(name), std::move(what), std::move(spec), std::move(expected)});
    };
    auto g = [](nlohmann::json& s) -> nlohmann::json& { return s["sample"]["generate"]; };
    add("Ec_x100", "stiff contacts: Ec = 50 GPa (dt follows the translational estimate)",
        [&](nlohmann::json& s) { g(s)["contact"]["Ec_MPa"] = 50000; });
    add("alpha_r_x10", "rolling stiffness x10: dt follows the rotational estimate",
        [&](nlohmann::json& s) { g(s)["contact"]["alpha_r"] = 50; });
    add("p0_1kPa", "very low confinement, 1 kPa", [&](nlohmann::json& s) { g(s)["p0_kPa"] = 1; });
    add(
        // At 10 MPa the largest overlap of consolidation is 0.24 to 0.26 of R_mean, on either side
        // of the limit (0.25) depending on the step; 20 MPa is past it whatever the step.
        "p0_20MPa", "very high confinement, 20 MPa: overlaps pass the limit, 25 % of R_mean",
        [&](nlohmann::json& s) { g(s)["p0_kPa"] = 20000; }, "contacts too soft for this pressure");
    add("sigmaA_x100",
        "adhesion x100 of the loose preparation: 300 MPa (overlaps stay under the limit)",
        [&](nlohmann::json& s) {
            g(s)["adhesion_kPa"] = 300000;
            g(s)["target_porosity"] = 0.45;
        });
    add("mu_0", "frictionless contacts (rolling resistance kept)", [&](nlohmann::json& s) {
        s["contact"] = {{"constant_mu", 0.0}};
    });
    add("mu_max_10", "mu_max = 10 (Eq. 4 up to 10 at vanishing contact stress)",
        [&](nlohmann::json& s) {
            s["contact"] = {{"mu_max", 10.0}};
        });
    add("size_ratio_10", "grading from 0.1 to 1 mm (size ratio 10)", [&](nlohmann::json& s) {
        g(s)["psd"] = {{0.1, 0.0}, {0.3, 0.3}, {0.6, 0.7}, {1.0, 1.0}};
        g(s)["spheres"] = reduced ? 1500 : 4000;
    });
    add("loose_collapse", "n_t = 0.55 without adhesion: the open packing collapses in step 3",
        [&](nlohmann::json& s) { g(s)["target_porosity"] = 0.55; });
    // At I = 1 the largest overlap of the loading is 0.24 to 0.26 of R_mean, on either side of
    // the limit depending on the step (as p0 at 10 MPa); at 0.3 it stays below.
    add("rate_x100", "loading rate x100 of the default: inertial number 0.3",
        [&](nlohmann::json& s) { s["numerics"]["inertial_number"] = 0.3; });
    return cases;
}

StabilityOutcome run_stability_case(const StabilityCase& c) {
    StabilityOutcome o;
    o.name = c.name;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        const JobSpec spec = parsed_case(c);
        const JobOutput out = run_job(spec, {});
        o.stable = true;
        o.energy_error = out.summary.contains("energy")
                             ? out.summary["energy"]["relative_error"].get<double>()
                             : std::nan("");
    } catch (const std::exception& e) {
        o.error = e.what();
    }
    o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (c.expected_error.empty())
        o.as_expected = o.stable && std::abs(o.energy_error) < stability_energy_tolerance;
    else
        o.as_expected = !o.stable && o.error.find(c.expected_error) != std::string::npos;
    return o;
}

nlohmann::json to_json(const StabilityOutcome& o) {
    return {{"case", o.name},     {"stable", o.stable},
            {"error", o.error},   {"energy_error", o.energy_error},
            {"wall_s", o.wall_s}, {"as_expected", o.as_expected}};
}

} // namespace vsl::jobs

namespace vsl::jobs {

std::vector<StabilityCase> step_cases(bool reduced) {
    std::vector<StabilityCase> cases;
    if (reduced) return cases;
    // The recipes of docs/replication (generate_dense.json, generate_loose.json).
    for (const int spheres : {1000, 10000}) {
        nlohmann::json dense = base_spec(false), loose = base_spec(false);
        auto& gd = dense["sample"]["generate"];
        gd["spheres"] = spheres;
        gd["target_porosity"] = 0.37;
        gd["adhesion_kPa"] = 300;
        gd["p0_kPa"] = 350;
        auto& gl = loose["sample"]["generate"];
        gl["spheres"] = spheres;
        gl["target_porosity"] = 0.46;
        gl["adhesion_kPa"] = 3000;
        const std::string n = std::to_string(spheres);
        cases.push_back({"dense_" + n, "Table 1 dense sample, " + n + " spheres", dense, {}});
        cases.push_back({"loose_" + n, "Table 1 loose sample, " + n + " spheres", loose, {}});
    }
    return cases;
}

bool StepStudy::within_bounds() const {
    return bisected && estimate <= bounded_dt && estimate >= 0.7 * bounded_dt &&
           default_dt <= 0.95 * bounded_dt && default_dt >= 0.7 * bounded_dt;
}

StepStudy bisect_case_step(const StabilityCase& c, std::int64_t steps) {
    StepStudy st;
    st.name = c.name;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        const JobSpec spec = parsed_case(c);
        if (!spec.test) throw JobError("invalid spec: not a test");
        const TestSpec& t = *spec.test;
        JobSpec gen;
        gen.kind = JobKind::generate;
        gen.generation = t.sample.generate;
        const JobOutput made = run_job(gen, {});
        if (!made.sample) throw JobError("the generation made no sample");
        Scene s = load_checkpoint(made.sample->state);
        s.set_contact_params(t.contact.value_or(t.sample.generate.contact));
        set_test_integrator(s, t.numerics, t.p0.value_or(t.sample.generate.p0),
                            t); // as the element test does
        s.compute_forces();
        s.refresh_time_step();
        // The test's strain rate as the element test takes it, capped so that the trials' loading
        // stays within 2 % of axial strain: a small sample's cell would become too narrow for its
        // largest spheres.
        const double linear = s.linear_critical_time_step();
        const double test_rate = reference_rate(t.numerics, s, t.p0.value_or(t.sample.generate.p0));
        const double high = 1.3 * linear;
        set_drained_probe(s, std::min(test_rate, 0.02 / (static_cast<double>(steps) * high)));
        BoundedCriterion crit;
        crit.steps = steps;
        const StepBisection b = bisect_stable_step(s, 0.5 * linear, high, crit);
        if (!b.reference.bounded)
            throw JobError("not bounded even at half the linear limit (energy error " +
                           std::to_string(b.reference.energy_error) + ")");
        st.bisected = true;
        st.bounded_dt = b.bounded_dt;
        st.unbounded_dt = b.unbounded_dt;
        st.estimate = b.reference.min_estimate;
        st.default_dt = t.numerics.dt_safety * st.estimate;
        st.trials = b.trials;
        st.linear_dt = linear;
        st.history = b.history;
    } catch (const std::exception& e) {
        st.error = e.what();
    }
    st.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return st;
}

nlohmann::json to_json(const StepStudy& s) {
    nlohmann::json j = {{"case", s.name},
                        {"bisected", s.bisected},
                        {"bounded_dt_s", s.bounded_dt},
                        {"unbounded_dt_s", s.unbounded_dt},
                        {"estimate_s", s.estimate},
                        {"default_dt_s", s.default_dt},
                        {"trials", s.trials},
                        {"wall_s", s.wall_s},
                        {"within_bounds", s.within_bounds()}};
    if (s.bisected) {
        j["estimate_ratio"] = s.estimate / s.bounded_dt;
        j["default_ratio"] = s.default_dt / s.bounded_dt;
        j["linear_dt_s"] = s.linear_dt;
        nlohmann::json trials = nlohmann::json::array();
        for (const StepTrial& t : s.history)
            trials.push_back({{"dt_s", t.dt},
                              {"bounded", t.bounded},
                              {"energy_error", t.energy_error},
                              {"mean_stress_Pa", t.mean_stress}});
        j["history"] = trials;
    } else {
        j["error"] = s.error;
    }
    return j;
}

} // namespace vsl::jobs
