#include "jobs/stability_study.hpp"

#include "jobs/runner.hpp"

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
        "p0_10MPa", "very high confinement, 10 MPa: overlaps pass 20 % of the radius",
        [&](nlohmann::json& s) { g(s)["p0_kPa"] = 10000; }, "contacts too soft for this pressure");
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
    add("rate_x1000", "loading rate x1000 of the default: inertial number 1",
        [&](nlohmann::json& s) { s["numerics"]["inertial_number"] = 1.0; });
    return cases;
}

StabilityOutcome run_stability_case(const StabilityCase& c) {
    StabilityOutcome o;
    o.name = c.name;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        std::vector<Problem> problems;
        const JobSpec spec = parse_spec(c.spec, problems);
        if (!problems.empty())
            throw JobError("invalid spec: " + problems[0].field + " " + problems[0].message);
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
