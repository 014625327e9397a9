// Element tests on small samples: the qualitative responses of sections 4.3, 5 and 6, and the
// accuracy of the imposed constraints.
#include "fixtures.hpp"

using namespace vsl::jobs;
using namespace vsl::jobs::test;

TEST_CASE("dense drained: contraction then dilation, a q peak then softening", "[jobs][drained]") {
    auto spec = test_spec("drained", 1);
    spec["axial_strain_max"] = 0.12;
    const JobOutput o = run(spec, sample_hooks());
    const auto& s = o.summary;
    INFO(s.dump());
    CHECK(s["eps_v_max_contraction"].get<double>() > 0);                        // contraction first
    CHECK(s["eps_v_end"].get<double>() < -0.01);                                // then dilation
    CHECK(s["q_end_kPa"].get<double>() < 0.95 * s["q_peak_kPa"].get<double>()); // softening
    CHECK(s["eps1_at_q_peak"].get<double>() < 0.1);
    // sigma2 = sigma3 = p0 held within 1 %.
    CHECK(s["max_lateral_stress_error"].get<double>() < 0.01);
    const Series& m = main_series(o);
    CHECK(m.rows() >= 30);
    CHECK(m.column("eps1").back() >= 0.12);
}

TEST_CASE("a test counts its own steps, not its sample's generation", "[jobs][drained]") {
    // Generation at a converged rate takes some 250 000 steps at 10 000 spheres, ten times a
    // drained test: counted in, it made every test's "steps" the generation's.
    auto stored = test_spec("drained", 2);
    stored["axial_strain_max"] = 0.01;
    auto generated = stored;
    nlohmann::json gen = generation(0.46, 3000);
    gen.erase("kind");
    generated["sample"] = {{"generate", gen}};
    const JobOutput a = run(stored, sample_hooks());
    const JobOutput b = run(generated);
    const auto test_steps = a.summary["steps"].get<std::int64_t>();
    const auto generation_steps = b.summary["sample"]["steps"].get<std::int64_t>();
    INFO(test_steps << " test steps, " << generation_steps << " generation steps");
    REQUIRE(generation_steps > 1000);
    CHECK(std::abs(b.summary["steps"].get<std::int64_t>() - test_steps) < test_steps / 20);
}

TEST_CASE("loose drained: contraction", "[jobs][drained]") {
    auto spec = test_spec("drained", 2);
    spec["axial_strain_max"] = 0.08;
    const JobOutput o = run(spec, sample_hooks());
    const auto& s = o.summary;
    INFO(s.dump());
    CHECK(s["eps_v_end"].get<double>() > 0.005);
    CHECK(s["eps_v_end"].get<double>() >= 0.8 * s["eps_v_max_contraction"].get<double>());
    CHECK(s["max_lateral_stress_error"].get<double>() < 0.01);
}

TEST_CASE("loose undrained: q peaks, then p' collapses (static liquefaction)",
          "[jobs][undrained]") {
    auto spec = test_spec("undrained", 2);
    spec["axial_strain_max"] = 0.05;
    const JobOutput o = run(spec, sample_hooks());
    const auto& s = o.summary;
    INFO(s.dump());
    // q softens after its peak (to 0.505 of it at 5 % with the network's time step, 0.498 at
    // 6 %: this sample levels off there) while p' collapses, the mark of static liquefaction.
    CHECK(s["q_end_kPa"].get<double>() < 0.6 * s["q_peak_kPa"].get<double>());
    CHECK(s["p_end_kPa"].get<double>() < 0.2 * 300);
    // Isochoric within 1e-6, and du = p0 - sigma3' grows toward p0.
    CHECK(s["max_volume_change"].get<double>() < 1e-6);
    const Series& m = main_series(o);
    CHECK(m.column("du_kPa").back() > 0.8 * 300);
}

TEST_CASE("q-constant path: dilation, then collapse (Eq. 18)", "[jobs][q_constant]") {
    auto spec = test_spec("q_constant", 2);
    spec["q_kPa"] = 54;
    spec["stress_rate_kPa_s"] = -200000;
    const JobOutput o = run(spec, sample_hooks());
    const auto& s = o.summary;
    INFO(s.dump());
    REQUIRE(s.contains("dilation_peak"));
    CHECK(s["collapsed"].get<bool>());
    const Series& m = main_series(o);
    // eps_v when q first reached its target, then the dilation peak below it.
    const auto& q = m.column("q_kPa");
    const auto& ev = m.column("eps_v");
    std::size_t k = 0;
    while (k < q.size() && q[k] < 54) ++k;
    REQUIRE(k < q.size());
    CHECK(s["dilation_peak"]["eps_v"].get<double>() < ev[k] - 1e-3);
    CHECK(s["state_at_collapse"]["eps_v"].get<double>() >
          s["dilation_peak"]["eps_v"].get<double>());
    // q stays at its target along the path until the collapse (servo within 1 % of p0); the
    // last rows are the collapse itself, where the servo can no longer hold q.
    const auto& pc = m.column("p_kPa");
    for (std::size_t i = k + 1; i + 2 < q.size(); ++i) {
        INFO("row " << i << " of " << q.size() << ", p " << pc[i]);
        CHECK(std::abs(q[i] - 54) < 3.0);
    }
    // Rows every 0.1 % of eps1 on the constant-q path, so that a collapse (eps1 running on while
    // p hardly moves) can be read off them (R-fig12-collapse); a row follows the chunk that
    // crosses the mark, so a gap is 0.1 % plus at most one chunk's strain.
    const auto& e1 = m.column("eps1");
    double widest = 0;
    for (std::size_t i = k + 1; i + 1 < e1.size(); ++i)
        widest = std::max(widest, e1[i] - e1[i - 1]);
    CHECK(widest < 2e-3);
}

TEST_CASE("cyclic undrained: p' decreases cycle after cycle until liquefaction", "[jobs][cyclic]") {
    auto spec = test_spec("cyclic_undrained", 2);
    spec["q_cyc_kPa"] = 60;
    spec["max_cycles"] = 40;
    const JobOutput o = run(spec, sample_hooks());
    const auto& s = o.summary;
    INFO(s.dump());
    REQUIRE(s["liquefied"].get<bool>());
    const double n = s["N_liq"];
    CHECK(n >= 1);
    CHECK(n < 40);
    REQUIRE(s.contains("instability"));
    // The softening onset (the secant stiffness of a half cycle halved against the first
    // cycle's) comes before the sample has strained by 0.5 %, at a higher p'.
    REQUIRE(s.contains("softening_onset"));
    const auto& soft = s["softening_onset"];
    const auto& inst = s["instability"];
    CHECK(soft["first_cycle_da"].get<double>() > 0);
    CHECK(soft["cycle"].get<double>() >= 1);
    CHECK(soft["cycle"].get<double>() <= inst["cycle"].get<double>());
    CHECK(soft["p_kPa"].get<double>() > inst["p_kPa"].get<double>());
    const Series* cycles = nullptr;
    for (const auto& t : o.series)
        if (t.name == "cycles") cycles = &t;
    REQUIRE(cycles);
    const auto& p_end = cycles->column("p_end_kPa");
    REQUIRE(p_end.size() >= 2);
    for (std::size_t i = 1; i < p_end.size(); ++i) CHECK(p_end[i] < p_end[i - 1]);
    CHECK(s["max_volume_change"].get<double>() < 1e-6);
}

TEST_CASE("a fast cyclic test reverses at q_cyc, not past it", "[jobs][cyclic]") {
    // The q target ramps within a chunk: before the chunk was cut to land on q_cyc, q reached
    // 1.5 q_cyc at I = 0.01 on 10 000 spheres (1.18 at 3e-3), and N_liq followed the rate.
    auto spec = test_spec("cyclic_undrained", 2);
    spec["q_cyc_kPa"] = 60;
    spec["max_cycles"] = 4;
    spec["numerics"]["inertial_number"] = 0.01;
    const JobOutput o = run(spec, sample_hooks());
    const auto& q = main_series(o).column("q_kPa");
    REQUIRE(q.size() > 20);
    const double q_max = *std::max_element(q.begin(), q.end() - 1); // the last: the end state
    const double q_min = *std::min_element(q.begin(), q.end() - 1);
    CHECK(q_max < 60 * 1.02);
    CHECK(q_min > -60 * 1.02);
    CHECK(q_max > 60 * 0.98); // and it gets there
    CHECK(q_min < -60 * 0.98);
}

TEST_CASE("a cycle cap is reported as no liquefaction, not as N = cap", "[jobs][cyclic]") {
    auto spec = test_spec("cyclic_undrained", 1); // dense: no liquefaction in 2 cycles
    spec["q_cyc_kPa"] = 60;
    spec["max_cycles"] = 2;
    const JobOutput o = run(spec, sample_hooks());
    CHECK_FALSE(o.summary["liquefied"].get<bool>());
    CHECK(o.summary["N_liq"].is_null());
    CHECK(o.summary["cycles_run"].get<double>() == 2.0);
    CHECK_FALSE(o.summary.contains("softening_onset"));
}

TEST_CASE("stress-proportional path keeps b and p constant (Eqs. 13-15)", "[jobs][true_triaxial]") {
    auto spec = test_spec("proportional", 1);
    spec["p0_kPa"] = 500;
    spec["b"] = 0.667;
    spec["strain_turning_points"] = {0.02, 0.005, 0.02};
    const JobOutput o = run(spec, sample_hooks());
    const auto& s = o.summary;
    INFO(s.dump());
    CHECK(s["max_p_error"].get<double>() < 0.01);
    CHECK(s["max_b_error"].get<double>() < 0.01);
    const auto& eps1 = main_series(o).column("eps1");
    CHECK(*std::max_element(eps1.begin(), eps1.end()) >= 0.02);
}

TEST_CASE("circular stress path keeps p and I2 constant (Eqs. 16-17)", "[jobs][true_triaxial]") {
    auto spec = test_spec("circular", 1);
    spec["p0_kPa"] = 500;
    spec["I2_kPa"] = 420;
    spec["lode_end_deg"] = 240;
    spec["lode_rate_deg_s"] = 0.5 * 360 * 118.9 / 0.1; // half the default rate at this p0
    const JobOutput o = run(spec, sample_hooks());
    const auto& s = o.summary;
    INFO(s.dump());
    CHECK(s["max_p_error"].get<double>() < 0.01);
    // I2 is a difference of stresses: on 500 spheres its instantaneous noise is about 1 % of
    // I2 (halving the Lode rate does not reduce it), hence 2 % here; p holds within 1 %.
    CHECK(s["max_i2_error"].get<double>() < 0.02);
    const auto& lode = main_series(o).column("lode_deg");
    // The Lode angle went once around (-120 -> 240 degrees, atan2 wraps it into (-180, 180]).
    CHECK(*std::max_element(lode.begin(), lode.end()) > 170);
    CHECK(*std::min_element(lode.begin(), lode.end()) < -170);
}

TEST_CASE("a job resumed from a checkpoint gives a bit-identical result", "[jobs][checkpoint]") {
    auto spec = test_spec("undrained", 2);
    spec["axial_strain_max"] = 0.01;
    spec["numerics"]["checkpoint_every_s"] = 0.01;
    std::vector<std::string> checkpoints;
    JobHooks hooks = sample_hooks();
    hooks.checkpoint = [&](const std::string& c) { checkpoints.push_back(c); };
    const JobOutput full = run(spec, hooks);
    REQUIRE(checkpoints.size() >= 2);
    JobHooks plain = sample_hooks();
    const JobOutput resumed = run_job(parse_ok(spec), plain, &checkpoints[checkpoints.size() / 2]);
    const Series& a = main_series(full);
    const Series& b = main_series(resumed);
    REQUIRE(a.rows() == b.rows());
    CHECK(a.data == b.data);
    CHECK(full.summary == resumed.summary);
}

TEST_CASE("a test from an imported packing consolidates it to p0 first", "[jobs][import]") {
    vsl::Scene s = vsl::load_checkpoint(samples().at(1).state);
    vsl::Packing p;
    p.h = s.cell.h;
    p.positions = s.particles.pos;
    p.radii = s.particles.radius;
    nlohmann::json spec = test_spec("drained", 0);
    spec["sample"] = {
        {"packing", vsl::format_packing(p)},
        {"consolidation", {{"p0_kPa", 200}, {"numerics", {{"inertial_number", 0.01}}}}}};
    spec["axial_strain_max"] = 0.005;
    const JobOutput o = run(spec, {});
    CHECK(o.summary["p0_kPa"].get<double>() == 200);
    CHECK(std::abs(main_series(o).column("p_kPa").front() - 200) < 2);
    // The summary describes the packing that ran, not the generation defaults it did not run.
    CHECK(o.summary["spheres"].get<std::size_t>() == p.radii.size());
    CHECK(o.summary["sample"]["source"] == "packing");
    for (const char* key : {"seed", "target_porosity", "adhesion_kPa"}) {
        CHECK_FALSE(o.summary.contains(key));
        CHECK_FALSE(o.summary["sample"].contains(key));
    }
    CHECK_FALSE(o.summary.contains("generation_energy"));
    // Its contacts' elastic energy at import is the budget's start, not a change.
    CHECK(std::abs(o.summary["consolidation_energy"]["relative_error"].get<double>()) < 0.05);
}

TEST_CASE("a long cyclic undrained test keeps its energy balance over 60 cycles",
          "[jobs][cyclic][energy]") {
    // The protocol study's loose sample read as number passing (docs/protocol.md): with the
    // boundary work as a left point per step this test stopped at cycle 26 with its balance
    // broken (-5.07 % against the 5 % tolerance), at cycle 39 with dt_safety 0.7; the error
    // grew with dt x cycles. With the trapezoid it runs its 60 cycles.
    const nlohmann::json spec = {
        {"kind", "cyclic_undrained"},
        {"sample",
         {{"generate",
           {{"spheres", 2000},
            {"seed", 2},
            {"target_porosity", 0.46},
            {"adhesion_kPa", 3000},
            {"p0_kPa", 300},
            {"protocol", {{"grading", "number"}}},
            {"numerics", {{"inertial_number", 0.01}, {"density_scale", 100}}}}}}},
        {"p0_kPa", 300},
        {"cyclic_stress_ratio", 0.1},
        {"max_cycles", 60},
        {"numerics", {{"records", 100}}}};
    const JobOutput o = run(spec);
    INFO(o.summary.dump());
    CHECK(o.summary["cycles_run"].get<double>() == 60);
    CHECK(std::abs(o.summary["energy"]["relative_error"].get<double>()) < 0.025);
}
