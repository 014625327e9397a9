// The controller's shear components (engine/controller.hpp): simple shear of a periodic
// packing, the shear servo, and their checkpoint.
#include "helpers.hpp"

#include "engine/checkpoint.hpp"

#include <algorithm>
#include <catch2/catch.hpp>

using namespace vsl;
using namespace vsl::test;

namespace {

/// The regression suite's dense sample (300 spheres at 300 kPa) with the given contact law.
Scene dense_sample(const ContactParams& cp) {
    IntegratorParams ip;
    ip.density_scale = 100;
    return suite_sample("dense.txt", cp, ip);
}

ContactParams frictionless() {
    ContactParams cp;
    cp.use_constant_mu = true;
    cp.constant_mu = 0;
    cp.alpha_r = 0;
    return cp;
}

/// The normal strains held (rates 0), component k sheared at `rate` (compression-positive).
void simple_shear(Scene& s, int k, double rate) {
    s.controller.enabled = true;
    for (auto& a : s.controller.axes) a = AxisControl::rate(0);
    s.controller.drive_shear = true;
    s.controller.shear[k] = ShearControl::rate(rate);
}

double shear_stress(const Scene& s, int i, int j) {
    return 0.5 * (s.stress()(i, j) + s.stress()(j, i));
}

} // namespace

TEST_CASE("simple shear of a frictionless rolling-free packing: the shear stress takes the "
          "strain's sign, the stress stays symmetric and the cell follows L exactly",
          "[engine][shear]") {
    for (const double rate : {2.0, -2.0}) {
        Scene s = dense_sample(frictionless());
        REQUIRE_FALSE(s.contact_params().rolling());
        // The sample was made with friction: held at its pressure it first compacts into a
        // frictionless equilibrium, which its shear then moves from.
        s.controller.enabled = true;
        s.controller.max_strain_rate = 20;
        for (int a = 0; a < 3; ++a) s.controller.axes[a] = AxisControl::stress_on_axis(a, 3e5);
        s.run(20000);
        REQUIRE(s.stress().trace() / 3 == Approx(3e5).epsilon(0.05));
        s.cell.h_ref = s.cell.h; // strains from here
        const Mat3 h0 = s.cell.h;
        const double tau0 = shear_stress(s, 0, 1);
        simple_shear(s, 2, rate); // component 12: L(1, 0) = -rate
        double shift = h0(1, 0), elapsed = 0;
        for (int k = 0; k < 2000; ++k) {
            const double t0 = s.time;
            s.step();
            // The step's dt (a neighbour rebuild inside step() may set a new one). The affine
            // map of a step with L = -rate e2 e1^T is I + dt L (L^2 = 0).
            const double dt = s.time - t0;
            shift += (dt * -rate) * h0(0, 0);
            elapsed += dt;
        }
        const Mat3 l = s.cell.vel_grad;
        CHECK(l(1, 0) == -rate);
        CHECK(l.diagonal().isZero(0));
        CHECK((l(0, 1) == 0 && l(0, 2) == 0 && l(2, 0) == 0 && l(1, 2) == 0 && l(2, 1) == 0));
        // H's other entries do not move, bit for bit; the sheared one follows the sum of the
        // steps' increments to rounding.
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                if (!(r == 1 && c == 0)) CHECK(s.cell.h(r, c) == h0(r, c));
        CHECK(std::abs(s.cell.h(1, 0) - shift) <= 1e-9 * std::abs(shift));
        const double gamma = rate * elapsed;
        // gamma_12 = 2 eps_12 of the log strain equals the engineering shear gamma to its
        // second order (the log strain of a simple shear).
        const Mat3 eps = s.cell.log_strain();
        CHECK(eps(0, 1) + eps(1, 0) == Approx(gamma).epsilon(1e-4));
        const Mat3 sigma = s.stress();
        INFO("rate " << rate << " gamma " << gamma << " tau0 " << tau0 << " tau "
                     << shear_stress(s, 0, 1) << " p " << sigma.trace() / 3);
        // The shear stress moved with gamma, by more than the finite sample's scatter.
        CHECK((shear_stress(s, 0, 1) - tau0) * rate > 0.01 * sigma.trace() / 3);
        // Normal forces only: each contact's f (x) d is symmetric, and so is their sum.
        CHECK(std::abs(sigma(0, 1) - sigma(1, 0)) <= 1e-12 * sigma.norm());
        CHECK(std::abs(sigma(0, 2) - sigma(2, 0)) <= 1e-12 * sigma.norm());
        CHECK(std::abs(sigma(1, 2) - sigma(2, 1)) <= 1e-12 * sigma.norm());
    }
}

TEST_CASE("the shear servo holds a shear stress target beside a normal stress servo",
          "[engine][shear]") {
    ContactParams cp;
    cp.use_constant_mu = true;
    cp.constant_mu = 0.5;
    Scene s = dense_sample(cp);
    s.compute_forces();
    const double p0 = s.stress().trace() / 3;
    s.controller.enabled = true;
    s.controller.max_strain_rate = 20;
    for (int a = 0; a < 3; ++a) s.controller.axes[a] = AxisControl::stress_on_axis(a, p0);
    s.controller.drive_shear = true;
    const double target = 0.15 * p0;
    s.controller.shear[1] = ShearControl::stress(target); // component 13
    s.run(20000);
    INFO("p0 " << p0 << " tau13 " << shear_stress(s, 0, 2));
    CHECK(shear_stress(s, 0, 2) == Approx(target).epsilon(0.03));
    CHECK(s.stress()(0, 0) == Approx(p0).epsilon(0.03));
    // Only L(2, 0) shears: the other shear components hold their (zero) strain rates.
    CHECK(s.cell.vel_grad(2, 0) != 0);
    CHECK(s.cell.vel_grad(1, 0) == 0);
    CHECK(s.cell.vel_grad(2, 1) == 0);
}

TEST_CASE("a checkpoint keeps the shear controls and continues bit-identically",
          "[engine][shear][checkpoint]") {
    Scene a = dense_sample(frictionless());
    simple_shear(a, 0, 1.0);
    a.controller.shear[2] = ShearControl::stress(1e3);
    a.controller.shear[2].gain = 0.1;
    a.controller.axis_gain = Vec3(0, 0.07, 0);
    a.controller.axes[1] = AxisControl::stress_on_axis(1, 2e5);
    CHECK(a.controller.validate().empty());
    a.run(300);
    Scene b = load_checkpoint(save_checkpoint(a));
    CHECK(b.controller.drive_shear);
    CHECK(b.controller.shear[2].gain == 0.1);
    CHECK(b.controller.axis_gain[1] == 0.07);
    a.run(300);
    b.run(300);
    CHECK(save_checkpoint(a) == save_checkpoint(b));
    CellController bad;
    bad.shear[1].gain = 0;
    bad.axis_gain[2] = 2;
    const auto problems = bad.validate();
    CHECK(std::find(problems.begin(), problems.end(), "shear[1].gain must be in (0, 1]") !=
          problems.end());
    CHECK(std::find(problems.begin(), problems.end(), "axis_gain[2] must be in [0, 1]") !=
          problems.end());
}
