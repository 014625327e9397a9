#include "jobs/accuracy_study.hpp"

namespace vsl::jobs {

namespace {

using nlohmann::json;

/// A test of Table 1's calibration on a generated sample (section 4.1 preparation); `path`: the
/// fields of its loading path (how far, or which cycles).
json paper_test(const std::string& kind, double n_t, double adhesion_kpa, double p0_kpa,
                int spheres, const json& path) {
    json test = {{"kind", kind},
                 {"sample",
                  {{"generate",
                    {{"spheres", spheres},
                     {"seed", 1},
                     {"target_porosity", n_t},
                     {"adhesion_kPa", adhesion_kpa},
                     {"p0_kPa", p0_kpa},
                     // Generation is not what is studied: it runs fast and density-scaled.
                     {"numerics", {{"inertial_number", 0.01}, {"density_scale", 100}}}}}}},
                 {"numerics", {{"records", 200}}}};
    test.update(path);
    return test;
}

} // namespace

json accuracy_study_spec(bool reduced) {
    // The paper used 10 000 spheres; by hand here, 1000 (a 2-core machine, an hour).
    const int spheres = reduced ? 300 : 1000;
    const json strain = {{"axial_strain_max", reduced ? 0.1 : 0.15}};
    json tests = {{{"label", "drained dense"},
                   {"spec", paper_test("drained", 0.37, 0, 300, spheres, strain)}},
                  {{"label", "drained loose"},
                   {"spec", paper_test("drained", 0.46, 3000, 300, spheres, strain)}},
                  {{"label", "undrained loose"},
                   {"spec", paper_test("undrained", 0.46, 3000, 200, spheres, strain)}}};
    // Cheap to costly; the last value of each is the reference's. rotational_inertia_scale 0 is
    // the default's derived factor, 1 the spheres' own moments of inertia.
    // The reduced loading rung is 2x, I = 0.01: the fastest the full study finds below the seed
    // scatter at 1000 spheres (docs/accuracy.md). At I = 0.02 the 300-sphere q_peak moved by
    // 4.5 % against a single other seed's 2.4 % once the default step rose by 12 %.
    json ladders = reduced ? json{{"numerics.inertial_number", {0.01, 0.005}},
                                  {"numerics.dt_safety", {0.95, 0.5}},
                                  {"sample.generate.spheres", {200, 300}},
                                  {"numerics.damping", {0.4, 0.2}},
                                  {"numerics.density_scale", {100, 1}},
                                  {"numerics.rotational_inertia_scale", {0, 1}}}
                           : json{{"numerics.inertial_number", {0.01, 0.003, 0.001}},
                                  {"numerics.dt_safety", {0.95, 0.6, 0.3}},
                                  {"sample.generate.spheres", {250, 500, 1000}},
                                  {"numerics.damping", {0.4, 0.3, 0.2}},
                                  {"numerics.density_scale", {100, 10, 1}},
                                  {"numerics.rotational_inertia_scale", {0, 1}}};
    return {{"kind", "accuracy_study"},
            {"name", reduced ? "accuracy study (reduced)" : "accuracy study"},
            {"tests", tests},
            {"ladders", ladders},
            {"seeds", reduced ? json{2} : json{2, 3, 4}},
            // The full study runs every rung on the other seeds' samples too: a loose sample's
            // peak and residual follow its path (on one sample every rung moved the residual q
            // by 5 to 12 %), so one run over the scatter does not tell a bias of the setting.
            {"paired_seeds", reduced ? json::array() : json{2, 3, 4}}};
}

json cyclic_accuracy_study_spec(bool reduced) {
    // n_t 0.4465 gives Table 1's loose n0 = 0.444 (docs/protocol.md, sample_target); the test
    // runs from p0 = 300 kPa at Fig. 13's amplitude, the generation as Fig. 15's campaigns
    // (docs/campaigns/liquefaction_n0_10000.json), so seed k's sample is theirs.
    const json test = paper_test(
        "cyclic_undrained", 0.4465, 3000, 300, reduced ? 300 : 10000,
        {{"cyclic_stress_ratio", reduced ? 0.15 : 0.1}, {"max_cycles", reduced ? 100 : 400}});
    // Cheap to costly. The reference, 3e-4, is where N_liq stops moving with the rate at 2000
    // spheres (within 15 % of 1e-4 on three draws, docs/protocol.md, measured before the cyclic
    // servo's fix, when q overshot q_cyc by 2 % at 3e-4).
    json ladders = reduced ? json{{"numerics.inertial_number", {0.01, 0.003}}}
                           : json{{"numerics.inertial_number", {0.01, 0.003, 0.001, 0.0003}}};
    return {{"kind", "accuracy_study"},
            {"name", reduced ? "cyclic accuracy study (reduced)" : "cyclic accuracy study"},
            {"tests", json::array({{{"label", "cyclic undrained loose"}, {"spec", test}}})},
            {"ladders", ladders},
            {"seeds", reduced ? json{2} : json{2, 3, 4}},
            {"paired_seeds", reduced ? json{2} : json{2, 3, 4}}};
}

} // namespace vsl::jobs
