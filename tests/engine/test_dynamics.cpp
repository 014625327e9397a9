// Integration, periodicity and time-step checks on small scenes.
#include "helpers.hpp"

#include <catch2/catch.hpp>

using namespace vsl;
using namespace vsl::test;

namespace {
constexpr double r = 0.25e-3;

ContactParams no_rolling(double mu) {
    ContactParams cp;
    cp.use_constant_mu = true;
    cp.constant_mu = mu;
    cp.alpha_r = 0;
    return cp;
}

IntegratorParams undamped(double safety = 0.02) {
    IntegratorParams ip;
    ip.damping = 0;
    ip.dt_safety = safety;
    return ip;
}
} // namespace

TEST_CASE("an undamped elastic two-sphere collision conserves energy", "[engine][dynamics]") {
    // Stated tolerance: 1e-3 of the initial kinetic energy at dt = 0.02 x critical (the error is
    // first order in dt, from the steps where the contact opens and closes: 3e-3 at 0.1).
    SECTION("head-on") {
        Scene s = two_spheres(r, 0.8 * r, 1.8 * r + 2e-6, no_rolling(0.5), undamped());
        s.particles.vel[0] = Vec3(0.1, 0, 0);
        s.particles.vel[1] = Vec3(-0.1, 0, 0);
        const double e0 = kinetic_energy(s);
        bool touched = false;
        for (int k = 0; k < 200000; ++k) {
            s.step();
            touched = touched || s.contacts.touching[0];
            if (touched && !s.contacts.touching[0]) break;
        }
        REQUIRE(touched);
        REQUIRE(s.contacts.touching[0] == 0);
        INFO("relative energy change " << (kinetic_energy(s) - e0) / e0);
        CHECK(std::abs(kinetic_energy(s) - e0) < 1e-3 * e0);
        CHECK(s.particles.vel[0].x() < 0); // they bounced
    }
    SECTION("oblique, frictionless") {
        Scene s = two_spheres(r, r, 2 * r + 2e-6, no_rolling(0.0), undamped());
        s.particles.vel[0] = Vec3(0.1, 0.02, 0);
        s.particles.pos[1].y() -= 0.5 * r;
        const double e0 = kinetic_energy(s);
        for (int k = 0; k < 400000 && !(s.step_count > 10 && s.contacts.size() &&
                                        !s.contacts.touching[0] && s.particles.vel[1].norm() > 0);
             ++k)
            s.step();
        CHECK(s.particles.vel[1].norm() > 0.01);
        INFO("relative energy change " << (kinetic_energy(s) - e0) / e0);
        CHECK(std::abs(kinetic_energy(s) - e0) < 1e-3 * e0);
    }
}

TEST_CASE("a pair across a cell face gets the same forces as inside the cell",
          "[engine][periodic]") {
    ContactParams cp; // full model: Eq. 4 and rolling
    IntegratorParams ip;
    ip.damping = 0;
    ip.fixed_dt = 2e-8;
    const double side = 40 * r;
    auto make = [&](const Vec3& a) {
        Cell cell;
        cell.h = Mat3::Identity() * side;
        cell.vel_grad(0, 1) = 5.0; // shear: affine velocity differs between the two spheres
        cell.vel_grad(2, 2) = -2.0;
        const Vec3 b = a + Vec3(1.995 * r, 0.05 * r, -0.03 * r);
        Scene s(cell, {a, b}, {r, r}, cp, ip);
        s.particles.vel[0] = Vec3(0.01, 0.0, 0.02);
        s.particles.angvel[1] = Vec3(3.0, -2.0, 1.0);
        return s;
    };
    Scene inside = make(Vec3(0.5 * side, 0.5 * side, 0.5 * side));
    Scene across = make(Vec3(side - 0.5 * r, 0.5 * side, 0.5 * side)); // sphere 1 wraps to x ~ 0
    inside.run(60);
    across.run(60);
    REQUIRE(inside.contacts.size() == 1);
    REQUIRE(across.contacts.size() == 1);
    REQUIRE(inside.contacts.touching[0] == 1);
    REQUIRE(across.contacts.touching[0] == 1);
    REQUIRE(across.contacts.shift[0] != Cell::zero_shift);
    const Vec3 fi = inside.contacts.force_of(0), fa = across.contacts.force_of(0);
    CHECK((fi - fa).norm() <= 1e-9 * fi.norm());
    CHECK((inside.contacts.mr_of(0) - across.contacts.mr_of(0)).norm() <=
          1e-9 * inside.contacts.mr_of(0).norm());
}

TEST_CASE("affine deformation: particles with no fluctuating velocity follow H",
          "[engine][periodic]") {
    Cell cell;
    cell.h = Mat3::Identity() * 0.01;
    cell.vel_grad << -0.3, 0.2, 0.0, 0.0, 0.1, 0.0, 0.05, 0.0, 0.15;
    IntegratorParams ip;
    ip.fixed_dt = 1e-3;
    std::vector<Vec3> x;
    for (int k = 0; k < 8; ++k) x.push_back(Vec3(0.001 + 0.001 * k, 0.002 + 0.0009 * k, 0.005));
    Scene s(cell, x, std::vector<double>(8, 1e-4), no_rolling(0.5), ip);
    std::vector<Vec3> s0;
    for (const auto& p : s.particles.pos) s0.push_back(s.cell.inverse() * p);
    s.run(1000);
    double worst = 0;
    for (std::size_t k = 0; k < s0.size(); ++k)
        worst = std::max(worst, (s.cell.inverse() * s.particles.pos[k] - s0[k]).norm());
    CHECK(worst < 1e-12);
    CHECK(s.cell.h(0, 0) < 0.01); // the cell did deform
}

namespace {
/// Largest |overlap change| and |spin| reached over n steps of a bonded pair vibrating in a mode.
struct Amplitude {
    double delta = 0, spin = 0;
    bool broke = false;
    double estimate = 0, exact = 0; ///< estimated and analytic critical steps of the mode
};

Amplitude vibrate(double dt_factor, bool rotational) {
    ContactParams cp;
    cp.use_constant_mu = true;
    cp.constant_mu = 100; // no sliding
    cp.eta_r = 100;       // no rolling plasticity
    cp.alpha_r = rotational ? 5.0 : 0.0;
    cp.sigma_adhesion = 1e12; // a bilateral spring: the pair cannot separate
    IntegratorParams ip;
    ip.damping = 0;
    Scene s = two_spheres(r, r, 2 * r - 1e-7, cp, ip);
    s.compute_forces();
    const double crit = s.linear_critical_time_step();
    ip.fixed_dt = dt_factor * crit;
    s.set_integrator_params(ip);
    if (rotational) {
        s.particles.angvel[0] = Vec3(0, 0, 1.0); // bending mode: equal and opposite spins
        s.particles.angvel[1] = Vec3(0, 0, -1.0);
    } else {
        s.particles.vel[0] = Vec3(1e-3, 0, 0);
        s.particles.vel[1] = Vec3(-1e-3, 0, 0);
    }
    Amplitude a;
    a.estimate = crit;
    // Exact critical steps of the excited modes: 2 / omega with omega^2 = 2 k / (m or I).
    const double kn = cp.young_c * r, kr = cp.alpha_r * r * r * cp.alpha_t * kn;
    a.exact = rotational ? 2 / std::sqrt(2 * kr * s.particles.inv_inertia[0])
                         : 2 / std::sqrt(2 * kn * s.particles.inv_mass[0]);
    for (int k = 0; k < 3000; ++k) {
        s.step();
        if (!s.contacts.touching[0]) {
            a.broke = true;
            break;
        }
        const double delta = 2 * r - (s.particles.pos[1] - s.particles.pos[0]).norm() - 1e-7;
        a.delta = std::max(a.delta, std::abs(delta));
        a.spin = std::max(a.spin, s.particles.angvel[0].norm());
        if (!std::isfinite(a.delta) || a.spin > 1e6 || a.delta > 1e-3) break;
    }
    return a;
}
} // namespace

TEST_CASE("the critical time step estimate is tight", "[engine][timestep]") {
    SECTION("translational") {
        const Amplitude ok = vibrate(0.95, false), bad = vibrate(2.5, false);
        CHECK(ok.estimate <= ok.exact);
        CHECK(ok.estimate >= 0.85 * ok.exact);
        CHECK_FALSE(ok.broke);
        // Near the limit leapfrog amplifies the half-step velocity, not the amplitude's bound.
        CHECK(ok.delta < 1e-6); // initial offset 1e-7 from the bonded rest length
        CHECK((bad.broke || bad.delta > 100 * ok.delta));
    }
    SECTION("rotational, rolling stiffness dominated (alpha_r = 5)") {
        const Amplitude ok = vibrate(0.95, true), bad = vibrate(2.5, true);
        CHECK(ok.estimate <= ok.exact);
        CHECK(ok.estimate >= 0.85 * ok.exact);
        CHECK_FALSE(ok.broke);
        // Leapfrog near its limit shows half-step spins up to 1/sqrt(1 - (w dt / 2)^2) = 3.2
        // times the initial one at 0.95 of the limit; bounded means no growth beyond that.
        CHECK(ok.spin < 1.1 / std::sqrt(1 - 0.95 * 0.95));
        CHECK((bad.broke || bad.spin > 100.0));
    }
}

namespace {
/// Steps a two-sphere scene until the pair first overlaps, and returns the step at which the
/// kernel first saw it touching and the step at which it first overlapped by the positions
/// the step started from (the two are the same unless the kernel skipped the pair too long).
std::pair<int, int> first_touch(Scene& s, int max_steps) {
    int seen = -1, overlapped = -1;
    for (int k = 0; k < max_steps && seen < 0; ++k) {
        const Vec3 d = s.particles.pos[1] - s.particles.pos[0];
        const double rsum = s.particles.radius[0] + s.particles.radius[1];
        if (overlapped < 0 && d.squaredNorm() < rsum * rsum) overlapped = k;
        s.step();
        if (s.contacts.touching[0]) seen = k;
    }
    return {seen, overlapped};
}
} // namespace

TEST_CASE("a pair apart is tested again in time, however far it was (deadlines of the kernel)",
          "[engine][neighbours]") {
    const double r = 1e-4;
    IntegratorParams ip;
    ip.fixed_dt = 1e-7;
    ip.damping = 0;
    SECTION("closing by the spheres' own motion") {
        Scene s = two_spheres(r, r, 2.25 * r, ContactParams{}, ip);
        s.particles.vel[1] = Vec3(-0.25 * r / (150 * ip.fixed_dt), 0, 0); // about 150 steps
        const auto [seen, overlapped] = first_touch(s, 400);
        REQUIRE(overlapped > 100);
        CHECK(seen == overlapped);
    }
    SECTION("closing by the cell's deformation alone") {
        Scene s = two_spheres(r, r, 2.25 * r, ContactParams{}, ip);
        s.cell.vel_grad(0, 0) = -std::log(2.25 / 2.0) / (150 * ip.fixed_dt);
        const auto [seen, overlapped] = first_touch(s, 400);
        REQUIRE(overlapped > 100);
        CHECK(seen == overlapped);
    }
}
