// The critical step estimate against the largest fixed step that stays bounded (bisected here,
// short runs on small packings), and the exact two-sphere case.
#include "helpers.hpp"

#include "engine/checkpoint.hpp"
#include "engine/critical_step.hpp"
#include "engine/packing_io.hpp"
#include "engine/stable_step.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

using namespace vsl;
using namespace vsl::test;

namespace {

Scene from_packing_file(const std::string& name, const ContactParams& cp) {
    Scene s = suite_sample(name, cp);
    s.compute_forces();
    s.refresh_time_step();
    return s;
}

/// A cloud graded from 0.1 to 1 mm (size ratio 10) compressed until it carries load.
Scene size_ratio_10() {
    IntegratorParams ip;
    ip.density_scale = 100;
    Rng rng(3);
    const SizeDistribution psd({{0.1e-3, 0.0}, {0.3e-3, 0.3}, {0.6e-3, 0.7}, {1.0e-3, 1.0}});
    const Packing p = random_cloud(1000, psd, 0.7, rng);
    Cell cell;
    cell.h = p.h;
    cell.h_ref = p.h;
    Scene s(cell, p.positions, p.radii, ContactParams{}, ip);
    set_isotropic_rate(s, 100.0);
    while (connectivity(s).z < 4.5 && s.step_count < 400000) s.run(100); // some 20 MPa
    set_isotropic_rate(s, 0.0);
    s.run(5000);
    ip.density_scale = 1;
    s.set_integrator_params(ip);
    return s;
}

struct Measured {
    double estimate; ///< the smallest estimate along the reference run
    double linear;   ///< the linear limit at the start
    double bisected;
};

Measured measure(Scene s, std::int64_t steps) {
    const double linear = s.linear_critical_time_step();
    BoundedCriterion c;
    c.steps = steps;
    // Drained loading to 1 % axial strain in the bisection's time.
    set_drained_probe(s, 0.01 / (static_cast<double>(steps) * 1.3 * linear));
    const StepBisection b = bisect_stable_step(s, 0.5 * linear, 1.3 * linear, c);
    INFO("reference energy error " << b.reference.energy_error);
    REQUIRE(b.reference.bounded);
    REQUIRE(b.unbounded_dt > 0);
    return {b.reference.min_estimate, linear, b.bounded_dt};
}

void check_estimate(const Measured& m) {
    const double dt_default = IntegratorParams{}.dt_safety * m.estimate;
    INFO("estimate " << m.estimate << " linear " << m.linear << " bisected " << m.bisected
                     << ": estimate/bisected " << m.estimate / m.bisected << ", default/bisected "
                     << dt_default / m.bisected);
    CHECK(m.estimate <= m.bisected);
    CHECK(m.estimate >= 0.7 * m.bisected);
    CHECK(dt_default <= 0.95 * m.bisected);
    CHECK(dt_default >= 0.7 * m.bisected);
}

} // namespace

TEST_CASE("two equal spheres: the network estimate is the analytic step", "[engine][timestep]") {
    const double r = 0.25e-3;
    ContactParams cp;
    Scene s = two_spheres(r, r, 2 * r - 1e-7, cp);
    s.compute_forces();
    s.refresh_time_step();
    const Particles& P = s.particles;
    const double kn = cp.young_c * r, kt = cp.alpha_t * kn, kr = cp.alpha_r * r * r * kt;
    // The modes: normal 2 kn / m; tangential with the spins 7 kt / m (levers r, I = 0.4 m r^2);
    // bending 2 kr / I. Levers are r - delta / 2.
    const double a = r - 0.5e-7;
    const double w2 =
        std::max({2 * kn * P.inv_mass[0], kt * (2 + 2 * a * a / (0.4 * r * r)) * P.inv_mass[0],
                  2 * kr * P.inv_inertia[0]});
    CHECK(s.linear_critical_time_step() == Approx(2 / std::sqrt(w2)).epsilon(1e-6));
    CHECK(s.step_estimate().iterations <= 12);
}

TEST_CASE("the critical step estimate against the bisected stable step", "[engine][timestep]") {
    SECTION("dense Table 1 packing") {
        check_estimate(measure(from_packing_file("dense.txt", ContactParams{}), 20000));
    }
    SECTION("loose Table 1 packing") {
        check_estimate(measure(from_packing_file("loose.txt", ContactParams{}), 20000));
    }
    SECTION("rolling dominated, alpha_r = 50") {
        ContactParams cp;
        cp.alpha_r = 50;
        check_estimate(measure(from_packing_file("dense.txt", cp), 20000));
    }
    SECTION("size ratio 10") {
        check_estimate(measure(size_ratio_10(), 20000));
    }
}

TEST_CASE("contacts that form lower the step at once, and a rebuild estimates anew",
          "[engine][timestep]") {
    IntegratorParams ip;
    ip.density_scale = 100;
    Scene s = cloud_scene(300, 0.62, ContactParams{}, ip);
    const double lone = s.critical_time_step();
    set_isotropic_rate(s, 100.0);
    double lowest = lone;
    bool within_guard = true;
    while (connectivity(s).z < 4.0 && s.step_count < 100000) {
        s.step();
        lowest = std::min(lowest, s.dt() / ip.dt_safety);
        // The step never exceeds what the guard allows for the contacts that exist.
        const StepEstimate& e = s.step_estimate();
        within_guard =
            within_guard && s.dt() <= ip.dt_safety * s.nonlinear_margin * 2 /
                                          std::sqrt(std::max(e.floor, e.network + e.added_max)) *
                                          (1 + 1e-12);
    }
    CHECK(within_guard);
    REQUIRE(connectivity(s).z >= 4.0);
    CHECK(lowest < lone);
    CHECK(s.step_estimate().network > 0);
}

TEST_CASE("a warm-started estimate takes fewer iterations and agrees with a cold one",
          "[engine][timestep]") {
    Scene s = from_packing_file("dense.txt", ContactParams{});
    set_drained_probe(s, 5.0);
    std::vector<double> ritz;
    const NetworkOmega2 first =
        network_omega2(s.particles, s.contacts, s.cell, s.contact_params(), {nullptr, &ritz});
    REQUIRE(ritz.size() == 6 * s.particles.size());
    for (int k = 0; k < 2000; ++k) s.step(); // contacts open, form and slide
    const NetworkOmega2 cold = network_omega2(s.particles, s.contacts, s.cell, s.contact_params());
    const NetworkOmega2 warm =
        network_omega2(s.particles, s.contacts, s.cell, s.contact_params(), {&ritz, nullptr});
    INFO("first " << first.value << " cold " << cold.value << " (" << cold.iterations
                  << " iterations), warm " << warm.value << " (" << warm.iterations << ")");
    CHECK(cold.value != first.value); // the network did change
    CHECK(warm.iterations < cold.iterations);
    CHECK(warm.value == Approx(cold.value).epsilon(0.01));
    // A checkpoint carries the vector, so that a resumed run estimates from the same start.
    s.refresh_time_step();
    const Scene back = load_checkpoint(save_checkpoint(s));
    CHECK(back.step_estimate().ritz == s.step_estimate().ritz);
    CHECK_FALSE(s.step_estimate().ritz.empty());
}

TEST_CASE("the moments of inertia balanced: spins no stiffer than translations",
          "[engine][timestep]") {
    SECTION("two equal spheres: the ratio of the two analytic limits") {
        const double r = 0.25e-3;
        ContactParams cp;
        Scene s = two_spheres(r, r, 2 * r - 1e-7, cp);
        s.compute_forces(); // the contact forms
        const Particles& P = s.particles;
        const double kn = cp.young_c * r, kt = cp.alpha_t * kn, kr = cp.alpha_r * r * r * kt;
        const double a = r - 0.5e-7;
        // Rotations held: normal 2 kn / m, tangential 2 kt / m. Translations held: bending
        // 2 kr / I, the tangential spring through both levers 2 kt a^2 / I.
        const double translations = std::max(2 * kn, 2 * kt) * P.inv_mass[0];
        const double rotations = std::max(2 * kr, 2 * kt * a * a) * P.inv_inertia[0];
        CHECK(rotational_inertia_balance(P, s.contacts, s.cell, cp) ==
              Approx(rotations / translations).epsilon(1e-6));
    }
    SECTION("dense Table 1 packing: the step rises, the estimate stays within the bisected") {
        Scene s = from_packing_file("dense.txt", ContactParams{});
        const double before = s.linear_critical_time_step();
        IntegratorParams ip;
        ip.rotational_inertia_scale =
            rotational_inertia_balance(s.particles, s.contacts, s.cell, s.contact_params());
        INFO("balance " << ip.rotational_inertia_scale);
        CHECK(ip.rotational_inertia_scale > 5);
        s.set_integrator_params(ip);
        const double after = s.linear_critical_time_step();
        INFO("linear limit " << before << " -> " << after);
        CHECK(after > 2.5 * before);
        // balanced: scaling the spins further moves the limit little
        IntegratorParams more = ip;
        more.rotational_inertia_scale *= 4;
        Scene heavier = s;
        heavier.set_integrator_params(more);
        CHECK(heavier.linear_critical_time_step() < 1.25 * after);
        check_estimate(measure(s, 20000));
    }
    SECTION("no rolling resistance: the tangential levers alone need no scaling") {
        ContactParams cp;
        cp.alpha_r = 0;
        cp.eta_r = 0;
        Scene s = from_packing_file("dense.txt", cp);
        CHECK(rotational_inertia_balance(s.particles, s.contacts, s.cell, cp) < 1.5);
    }
}
