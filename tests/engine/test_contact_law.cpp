// Single-contact checks of the paper's contact law (Eqs. 1-12), analytic expectations.
#include "helpers.hpp"

#include "engine/contact_kernel.hpp"
#include "engine/measure.hpp"

#include <catch2/catch.hpp>

using namespace vsl;
using namespace vsl::test;

namespace {
constexpr double r1 = 0.2e-3, r2 = 0.3e-3;

ContactParams frictional(double mu_min, double mu_max) {
    ContactParams cp;
    cp.mu_min = mu_min;
    cp.mu_max = mu_max;
    cp.alpha_r = 0; // rolling off unless a test wants it
    return cp;
}

IntegratorParams fixed_step(double dt) {
    IntegratorParams ip;
    ip.fixed_dt = dt;
    ip.damping = 0;
    return ip;
}

/// Drives a constant relative velocity of sphere 1 without moving it (kinematic loading of the
/// incremental springs) for n force evaluations.
void load_kinematically(Scene& s, const Vec3& v1, const Vec3& w1, int n) {
    s.particles.vel[1] = v1;
    s.particles.angvel[1] = w1;
    for (int k = 0; k < n; ++k) s.compute_forces();
}
} // namespace

TEST_CASE("normal force follows Eq. 1 with kn from Eq. 9", "[engine][contact]") {
    const double delta = 1e-6;
    Scene s = two_spheres(r1, r2, r1 + r2 - delta, frictional(0.5, 0.5), fixed_step(1e-8));
    s.compute_forces();
    REQUIRE(s.contacts.size() == 1);
    const double kn = ContactParams{}.young_c * 2 * r1 * r2 / (r1 + r2);
    const Vec3 f0 = s.contacts.force_of(0);
    CHECK(f0.x() == Approx(-kn * delta).epsilon(1e-9)); // pushes sphere 0 away from sphere 1
    CHECK(std::abs(f0.y()) < 1e-20);
    CHECK(std::abs(f0.z()) < 1e-20);
    // The stress of a single contact: sigma_xx = fn * dist / V, compression-positive.
    CHECK(s.stress()(0, 0) == Approx(kn * delta * (r1 + r2 - delta) / s.cell.volume()));
}

TEST_CASE("friction coefficient of Eq. 4", "[engine][contact]") {
    // Of sigma_c / sigma_c^R: mu_max at zero contact stress, the mean at the reference.
    CHECK(kernel_base::friction_eq4(0.0, 0.35, 1.22) == Approx(1.22));
    CHECK(kernel_base::friction_eq4(1.0, 0.35, 1.22) == Approx((0.35 + 1.22) / 2));
    CHECK(kernel_base::friction_eq4(1e6, 0.35, 1.22) == Approx(0.35).epsilon(1e-5));
}

TEST_CASE("sliding stops at the Coulomb limit of Eq. 3 with mu from Eq. 4", "[engine][contact]") {
    const double rm = 2 * r1 * r2 / (r1 + r2);
    const ContactParams cp = frictional(0.35, 1.22);
    const double kn = cp.young_c * rm;

    SECTION("at sigma_c = sigma_c^R, mu = (mu_min + mu_max) / 2") {
        const double fn = cp.sigma_c_ref * pi * rm * rm;
        Scene s = two_spheres(r1, r2, r1 + r2 - fn / kn, cp, fixed_step(1e-7));
        load_kinematically(s, Vec3(0, 0.05, 0), Vec3::Zero(), 2000);
        CHECK(s.contacts.ft_of(0).norm() == Approx(0.5 * (0.35 + 1.22) * fn).epsilon(1e-9));
        CHECK(s.contacts.ft_of(0).y() > 0); // drags sphere 0 along sphere 1's motion
    }
    SECTION("at a vanishing contact stress, mu -> mu_max") {
        const double fn = 1e-6 * cp.sigma_c_ref * pi * rm * rm;
        Scene s = two_spheres(r1, r2, r1 + r2 - fn / kn, cp, fixed_step(1e-7));
        load_kinematically(s, Vec3(0, 0, -0.05), Vec3::Zero(), 2000);
        CHECK(s.contacts.ft_of(0).norm() == Approx(1.22 * fn).epsilon(1e-5));
    }
    SECTION("below the limit the spring is elastic: |ft| = kt |u_t| (Eq. 2)") {
        const double fn = cp.sigma_c_ref * pi * rm * rm;
        Scene s = two_spheres(r1, r2, r1 + r2 - fn / kn, cp, fixed_step(1e-9));
        load_kinematically(s, Vec3(0, 1e-3, 0), Vec3::Zero(), 10);
        CHECK(s.contacts.ft_of(0).norm() == Approx(cp.alpha_t * kn * 10 * 1e-3 * 1e-9));
    }
}

TEST_CASE("rolling moment is capped by Eq. 8", "[engine][contact]") {
    ContactParams cp = frictional(0.5, 0.5);
    cp.alpha_r = 5;
    cp.eta_r = 0.25;
    const double delta = 2e-6;
    Scene s = two_spheres(r1, r2, r1 + r2 - delta, cp, fixed_step(1e-7));
    const double kn = cp.young_c * 2 * r1 * r2 / (r1 + r2);
    SECTION("elastic: Eq. 7 with kr from Eq. 9") {
        load_kinematically(s, Vec3::Zero(), Vec3(0, 0, 1e-3), 10);
        const double kr = cp.alpha_r * r1 * r2 * cp.alpha_t * kn;
        CHECK(s.contacts.mr_of(0).z() == Approx(kr * 10 * 1e-3 * 1e-7));
    }
    SECTION("plastic cap") {
        load_kinematically(s, Vec3::Zero(), Vec3(0, 0, 50.0), 5000);
        CHECK(s.contacts.mr_of(0).norm() == Approx(kn * delta * 0.25 * r1).epsilon(1e-9));
        // Moment on sphere 0 opposes the relative rotation: same sense as sphere 1's spin.
        CHECK(s.contacts.mr_of(0).z() > 0);
    }
    SECTION("twisting creates no moment: the model has no twisting resistance") {
        load_kinematically(s, Vec3::Zero(), Vec3(10.0, 0, 0), 100);
        CHECK(s.contacts.mr_of(0).norm() == 0.0);
    }
}

TEST_CASE("adhesion: tensile limit of Eq. 11 and shear limit of Eq. 12", "[engine][contact]") {
    ContactParams cp = frictional(0.4, 0.4);
    cp.sigma_adhesion = 1e6;
    const double fa = cp.sigma_adhesion * r1 * r1; // Eq. 10, min radius r1
    const double kn = cp.young_c * 2 * r1 * r2 / (r1 + r2);

    SECTION("a stretched contact holds tension up to F_A and then breaks") {
        Scene s = two_spheres(r1, r2, r1 + r2 - 1e-7, cp, fixed_step(1e-7));
        s.compute_forces(); // the contact forms on overlap
        REQUIRE(s.contacts.touching[0] == 1);
        const double stretch_ok = 0.9 * fa / kn, stretch_bad = 1.1 * fa / kn;
        s.particles.pos[1].x() = s.particles.pos[0].x() + r1 + r2 + stretch_ok;
        s.compute_forces();
        CHECK(s.contacts.touching[0] == 1);
        CHECK(s.contacts.force_of(0).x() == Approx(0.9 * fa)); // pulls sphere 0 toward sphere 1
        s.particles.pos[1].x() = s.particles.pos[0].x() + r1 + r2 + stretch_bad;
        s.compute_forces();
        CHECK(s.contacts.touching[0] == 0);
        CHECK(s.contacts.force_of(0).norm() == 0.0);
    }
    SECTION("shear strength mu Fn + F_A") {
        const double fn = 0.5 * fa;
        Scene s = two_spheres(r1, r2, r1 + r2 - fn / kn, cp, fixed_step(1e-7));
        load_kinematically(s, Vec3(0, 0.5, 0), Vec3::Zero(), 3000);
        CHECK(s.contacts.ft_of(0).norm() == Approx(0.4 * fn + fa).epsilon(1e-9));
    }
    SECTION("a fragile bond is lost at the first slip: the shear limit drops to mu Fn and "
            "the contact no longer holds tension, until it opens and forms again") {
        ContactParams fragile = cp;
        fragile.adhesion_lost_at_slip = true;
        const double fn = 0.5 * fa;
        Scene s = two_spheres(r1, r2, r1 + r2 - fn / kn, fragile, fixed_step(1e-7));
        s.compute_forces();
        REQUIRE(s.contacts.bond_lost.size() == 1);
        // Before it slides: the same shear spring as a kept bond, and the bond stays.
        load_kinematically(s, Vec3(0, 0.5, 0), Vec3::Zero(), 5);
        CHECK(s.contacts.bond_lost[0] == 0);
        load_kinematically(s, Vec3(0, 0.5, 0), Vec3::Zero(), 3000);
        CHECK(s.contacts.bond_lost[0] == 1);
        CHECK(s.contacts.ft_of(0).norm() == Approx(0.4 * fn).epsilon(1e-9)); // Eq. 3 alone
        // A stretch that a whole bond holds (0.9 F_A) opens it.
        s.particles.vel[1].setZero();
        s.particles.pos[1].x() = s.particles.pos[0].x() + r1 + r2 + 0.9 * fa / kn;
        s.compute_forces();
        CHECK(s.contacts.touching[0] == 0);
        CHECK(s.contacts.bond_lost[0] == 0);
        // Formed again on overlap, it is bonded: it holds that stretch.
        s.particles.pos[1].x() = s.particles.pos[0].x() + r1 + r2 - 1e-7;
        s.compute_forces();
        REQUIRE(s.contacts.touching[0] == 1);
        s.particles.pos[1].x() = s.particles.pos[0].x() + r1 + r2 + 0.9 * fa / kn;
        s.compute_forces();
        CHECK(s.contacts.touching[0] == 1);
        CHECK(s.contacts.force_of(0).x() == Approx(0.9 * fa));
    }
    SECTION("a scene without fragile bonds keeps no bond states") {
        Scene s = two_spheres(r1, r2, r1 + r2 - 1e-7, cp, fixed_step(1e-7));
        s.compute_forces();
        CHECK(s.contacts.bond_lost.empty());
    }
    SECTION("without adhesion a separated pair carries nothing") {
        ContactParams dry = cp;
        dry.sigma_adhesion = 0;
        Scene s = two_spheres(r1, r2, r1 + r2 - 1e-7, dry, fixed_step(1e-7));
        s.compute_forces();
        s.particles.pos[1].x() += 2e-7;
        s.compute_forces();
        CHECK(s.contacts.touching[0] == 0);
    }
}

TEST_CASE("a rigid-body rotation of a loaded pair leaves force and moment magnitudes unchanged",
          "[engine][contact]") {
    ContactParams cp = frictional(0.5, 0.5);
    cp.alpha_r = 5;
    cp.eta_r = 0.25;
    const double delta = 2e-6, dt = 1e-6;
    Scene s = two_spheres(r1, r2, r1 + r2 - delta, cp, fixed_step(dt));
    // Preload the tangential spring and the rolling spring, below their limits.
    load_kinematically(s, Vec3(0, 0, 2e-3), Vec3(0, 1.0, 0.5), 100);
    s.particles.vel[1].setZero();
    s.particles.angvel[1].setZero();
    s.compute_forces();
    const double f0 = s.contacts.force_of(0).norm(), m0 = s.contacts.mr_of(0).norm();
    REQUIRE(s.contacts.ft_of(0).norm() > 0.01 * f0);
    REQUIRE(m0 > 0);

    // Rotate the pair rigidly by 90 degrees about an oblique axis through its centre, with the
    // matching velocities and spins, evaluating forces at every increment.
    const Vec3 axis = Vec3(1, 2, 3).normalized();
    const int n = 2000;
    const double omega = (pi / 2) / (n * dt);
    const Vec3 centre = 0.5 * (s.particles.pos[0] + s.particles.pos[1]);
    const Eigen::AngleAxisd inc(omega * dt, axis);
    for (int k = 0; k < n; ++k) {
        for (int p = 0; p < 2; ++p) {
            s.particles.pos[p] = centre + inc * (s.particles.pos[p] - centre);
            s.particles.vel[p] = (omega * axis).cross(s.particles.pos[p] - centre);
            s.particles.angvel[p] = omega * axis;
        }
        s.compute_forces();
    }
    CHECK(s.contacts.force_of(0).norm() == Approx(f0).epsilon(1e-9));
    CHECK(s.contacts.mr_of(0).norm() == Approx(m0).epsilon(1e-9));
    // The normal part is unchanged too; the tangential force turned with the pair.
    const Vec3 n_now = (s.particles.pos[1] - s.particles.pos[0]).normalized();
    CHECK(std::abs(s.contacts.ft_of(0).dot(n_now)) < 1e-9 * f0);
}

TEST_CASE("the deepest contact is found with its spheres and its force (Eqs. 1, 6, 9)",
          "[engine][contact]") {
    const double delta = 0.3 * 2 * r1 * r2 / (r1 + r2); // 0.3 R_mean
    Scene s = two_spheres(r1, r2, r1 + r2 - delta, frictional(0.5, 0.5), fixed_step(1e-8));
    s.compute_forces();
    const DeepestContact d = deepest_contact(s, 0.25);
    CHECK(d.overlap_ratio == Approx(0.3));
    CHECK(d.r_small == r1);
    CHECK(d.r_large == r2);
    const double kn = s.contact_params().young_c * 2 * r1 * r2 / (r1 + r2);
    CHECK(d.normal_force == Approx(kn * delta));
    CHECK(d.mean_normal_force == Approx(kn * delta));
}
