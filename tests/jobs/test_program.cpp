// Loading programs (jobs/paths/program.cpp): the fixed diagonal kinds written as programs give
// their results, a simple shear and its cycles run and resume, and a bad program is refused
// with every problem named.
#include "fixtures.hpp"

using namespace vsl::jobs;
using namespace vsl::jobs::test;

namespace {

bool names(const std::vector<Problem>& p, const std::string& field, const std::string& text) {
    for (const auto& x : p)
        if (x.field == field && x.message.find(text) != std::string::npos) return true;
    return false;
}

std::string all(const std::vector<Problem>& p) {
    std::string s;
    for (const auto& x : p) s += x.field + ": " + x.message + "\n";
    return s;
}

nlohmann::json program(std::int64_t sample, nlohmann::json stages) {
    nlohmann::json j = test_spec("program", sample);
    j["stages"] = std::move(stages);
    return j;
}

/// The summary's end values that a program and the fixed kind it writes share.
void check_same_end(const JobOutput& fixed, const JobOutput& prog) {
    INFO(fixed.summary.dump() << "\n" << prog.summary.dump());
    for (const char* key : {"steps", "eps1_end", "eps_v_end", "q_end_kPa", "p_end_kPa", "e_end",
                            "q_peak_kPa", "eps1_at_q_peak", "p_min_kPa"})
        CHECK(fixed.summary[key] == prog.summary[key]);
    const Series &a = main_series(fixed), &b = main_series(prog);
    CHECK(a.rows() == b.rows());
    for (const char* column : {"time", "eps1", "eps2", "eps3", "s1_kPa", "s2_kPa", "s3_kPa"})
        CHECK(a.column(column).back() == b.column(column).back());
}

} // namespace

TEST_CASE("drained and undrained compressions written as programs equal the fixed kinds",
          "[jobs][program]") {
    SECTION("drained: eps11 at the reference rate, s22 = s33 = p0 held") {
        auto fixed = test_spec("drained", 1);
        fixed["axial_strain_max"] = 0.01;
        fixed["p0_kPa"] = 300;
        auto prog = program(1, {{{"name", "compression"},
                                 {"control",
                                  {{"11", {{"rate", 1}}},
                                   {"22", {{"target_kPa", 300}}},
                                   {"33", {{"target_kPa", 300}}}}},
                                 {"stop", {{"eps11_above", 0.01}}}}});
        prog["p0_kPa"] = 300;
        check_same_end(run(fixed, sample_hooks()), run(prog, sample_hooks()));
    }
    SECTION("undrained: eps11 at the reference rate, 22 and 33 free at constant volume") {
        auto fixed = test_spec("undrained", 2);
        fixed["axial_strain_max"] = 0.01;
        const auto prog = program(2, {{{"drainage", "constant_volume"},
                                       {"control", {{"11", {{"rate", 1}}}}},
                                       {"stop", {{"eps11_above", 0.01}}}}});
        const JobOutput a = run(fixed, sample_hooks()), b = run(prog, sample_hooks());
        check_same_end(a, b);
        CHECK(a.summary["max_volume_change"] == b.summary["max_volume_change"]);
    }
}

namespace {
/// Drained simple shear at s11 = 300 kPa (x1 vertical), then constant-volume stress cycles.
nlohmann::json simple_shear_then_cycles() {
    return program(
        1, {{{"name", "drained shear"},
             {"control",
              {{"11", {{"target_kPa", 300}}},
               {"22", {{"rate", 0}}},
               {"33", {{"rate", 0}}},
               {"12", {{"rate", 1}}}}},
             {"stop", {{"gamma12_above", 0.004}}}},
            {{"name", "cyclic shear"},
             {"drainage", "constant_volume"},
             {"control",
              {{"11", {{"rate", 0}}},
               {"22", {{"rate", 0}}},
               {"33", {{"rate", 0}}},
               {"12", {{"cycles", {{"low_kPa", -40}, {"high_kPa", 40}}}}}}},
             {"stop", {{"cycles", 2}, {"ru_11_above", 0.95}, {"gamma12_abs_above", 0.0375}}}}});
}
} // namespace

TEST_CASE("a drained simple shear, then constant-volume shear cycles", "[jobs][program]") {
    auto spec = simple_shear_then_cycles();
    spec["numerics"]["checkpoint_every_s"] = 0.01;
    std::vector<std::string> checkpoints;
    JobHooks hooks = sample_hooks();
    hooks.checkpoint = [&](const std::string& c) { checkpoints.push_back(c); };
    const JobOutput o = run(spec, hooks);
    const auto& stages = o.summary["stages"];
    INFO(o.summary.dump());
    REQUIRE(stages.size() == 2);
    const auto& shear = stages["drained shear"];
    const auto& cycles = stages["cyclic shear"];
    CHECK(shear["index"] == 0);
    CHECK(shear["ended_by"] == "gamma12_above");
    // The shear stress took the shear strain's sign, s11 stayed at its target, and the
    // other shear components stayed out.
    CHECK(shear["s12_kPa"].get<double>() > 10);
    // the peak mobilised ratio, at a shear strain within the stage, at least its end value
    CHECK(shear["tau12_over_s11_peak"].get<double>() >= shear["tau12_over_s11"].get<double>());
    CHECK(shear["gamma12_at_peak"].get<double>() > 0);
    CHECK(shear["gamma12_at_peak"].get<double>() <= shear["gamma12"].get<double>());
    CHECK(shear["s11_kPa"].get<double>() == Approx(300).epsilon(0.02));
    CHECK(std::abs(shear["gamma13"].get<double>()) < 1e-12);
    CHECK(std::abs(shear["gamma23"].get<double>()) < 1e-12);
    CHECK(cycles["ended_by"].get<std::string>() != "");
    // Constant volume: the normal strain rates held at 0, the volume with them (the log
    // strains' trace is -ln det F, whatever the shear does to their diagonal).
    const auto eps_v = [](const nlohmann::json& s) {
        return s["eps11"].get<double>() + s["eps22"].get<double>() + s["eps33"].get<double>();
    };
    CHECK(std::abs(eps_v(cycles) - eps_v(shear)) < 1e-12);
    CHECK(cycles["CSR"].get<double>() == Approx(40 / shear["s11_kPa"].get<double>()));
    const Series& m = main_series(o);
    CHECK(m.column("s12_kPa").size() == m.rows());
    // A resumed program gives the same result, bit for bit.
    REQUIRE(checkpoints.size() >= 2);
    JobHooks plain = sample_hooks();
    const JobOutput resumed = run_job(parse_ok(spec), plain, &checkpoints[checkpoints.size() / 2]);
    CHECK(main_series(resumed).data == m.data);
    CHECK(resumed.summary == o.summary);
}

TEST_CASE("a program is validated before it is queued, every problem named",
          "[jobs][program][spec]") {
    auto j = program(
        1, {{{"control",
              {{"11", {{"rate", 1}, {"target_kPa", 3}}},
               {"22", {{"free", true}}},
               {"21", {{"rate", 1}}},
               {"12", {{"cycles", {{"low_kPa", 5}, {"high_kPa", -5}}}}},
               {"13", {{"cycles", {{"low_kPa", -5}, {"high_kPa", 5}}}}}}},
             {"stop", {{"eps11_above", 2}, {"cycles", 1}, {"colour", 1}}}},
            {{"drainage", "constant_volume"},
             {"control", {{"11", {{"rate", 1}}}, {"22", {{"rate", 0}}}, {"33", {{"hold", true}}}}},
             {"stop", nlohmann::json::object()}}});
    const auto p = validate_spec(j);
    INFO(all(p));
    CHECK(names(p, "stages[0].control.11", "exactly one of"));
    CHECK(names(p, "stages[0].control.22.free", "constant_volume"));
    CHECK(names(p, "stages[0].control.33", "is required in a drained stage"));
    CHECK(names(p, "stages[0].control.21", "unknown field"));
    CHECK(names(p, "stages[0].control.12.cycles.high_kPa", "above low_kPa"));
    CHECK(names(p, "stages[0].control", "at most one component"));
    CHECK(names(p, "stages[0].stop.eps11_above", "[-1, 1]"));
    CHECK(names(p, "stages[0].stop.colour", "unknown field"));
    CHECK(names(p, "stages[1].control", "free"));
    CHECK(names(p, "stages[1].stop", "at least one condition"));
    CHECK(validate_spec(program(1, nlohmann::json::array())).size() == 1);
    // An unknown kind is refused with the known ones named, never read as another.
    auto k = test_spec("triaxial", 1);
    CHECK(names(validate_spec(k), "kind", "allowed: generate, drained"));
    CHECK(names(validate_spec(k), "kind", "program"));
}

TEST_CASE("a program's canonical spec parses back to itself", "[jobs][program][spec]") {
    const JobSpec s = parse_ok(simple_shear_then_cycles());
    const auto c = canonical_spec(s);
    CHECK(c["kind"] == "program");
    CHECK(c["stages"][1]["control"]["12"]["cycles"]["waveform"] == "triangle");
    CHECK(c["stages"][0]["drainage"] == "drained");
    CHECK(canonical_spec(parse_ok(c)) == c);
}

TEST_CASE("presets: a K0 compression beside Jaky's K0, and a cyclic simple shear at a CSR",
          "[jobs][program]") {
    auto k0 = test_spec("program", 1);
    k0["preset"] = {{"name", "k0"}, {"s11_kPa", 400}, {"phi_deg", 35}};
    const JobOutput a = run(k0, sample_hooks());
    INFO(a.summary.dump());
    const auto& s = a.summary["stages"]["K0 compression"];
    CHECK(s["ended_by"] == "s11_kPa_above");
    CHECK(std::abs(s["eps22"].get<double>()) < 1e-12); // no lateral strain, to rounding
    CHECK(std::abs(s["eps33"].get<double>()) < 1e-12);
    CHECK(s["K0"].get<double>() > 0.2);
    CHECK(s["K0"].get<double>() < 1.0);
    CHECK(s["K0_jaky"].get<double>() == Approx(1 - std::sin(35 * vsl::pi / 180)));

    auto cyclic = test_spec("program", 2);
    cyclic["p0_kPa"] = 300;
    cyclic["preset"] = {{"name", "cyclic_simple_shear"}, {"csr", 0.2}, {"max_cycles", 3}};
    const JobSpec spec = parse_ok(cyclic);
    const auto c = canonical_spec(spec);
    REQUIRE(c["stages"].size() == 1);
    CHECK(c["stages"][0]["drainage"] == "constant_volume");
    CHECK(c["stages"][0]["control"]["12"]["cycles"]["high_kPa"] == Approx(60));
    CHECK(c["stages"][0]["stop"]["ru_11_above"] == 0.95);
    CHECK(c["stages"][0]["stop"]["gamma12_abs_above"] == 0.0375);
    CHECK_FALSE(c.contains("preset"));
    CHECK(canonical_spec(parse_ok(c)) == c);
    const JobOutput b = run_job(spec, sample_hooks());
    const auto& t = b.summary["stages"]["cyclic simple shear"];
    INFO(b.summary.dump());
    CHECK(t["CSR"].get<double>() == Approx(0.2).epsilon(0.02));
    CHECK(t.contains("N_liq"));
    if (!t["N_liq"].is_null())
        CHECK((t["ended_by"] == "ru_11_above" || t["ended_by"] == "gamma12_abs_above"));

    auto no_p0 = test_spec("program", 2);
    no_p0["preset"] = {{"name", "cyclic_simple_shear"}, {"csr", 0.2}};
    CHECK(names(validate_spec(no_p0), "preset.csr", "p0_kPa"));
    no_p0["stages"] = nlohmann::json::array();
    CHECK(names(validate_spec(no_p0), "stages", "exactly one of stages"));
}
