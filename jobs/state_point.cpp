#include "jobs/state_point.hpp"

#include "engine/measure.hpp"

#include <cmath>

namespace vsl::jobs {

StatePoint measure_state(const Scene& s, double t0, double reference_rate) {
    StatePoint sp;
    sp.time = s.time - t0;
    const Mat3 strain = s.cell.log_strain();
    sp.eps = strain.diagonal();
    sp.eps_v = sp.eps.sum();
    const Mat3 sig = s.stress();
    sp.sigma = sig.diagonal();
    for (int k = 0; k < 3; ++k) {
        const int i = shear_axes[k][0], j = shear_axes[k][1];
        sp.tau[k] = 0.5 * (sig(i, j) + sig(j, i));
        sp.gamma[k] = strain(i, j) + strain(j, i);
    }
    sp.p = sig.trace() / 3;
    sp.q = sp.sigma[0] - 0.5 * (sp.sigma[1] + sp.sigma[2]);
    // Eq. 16 on the stresses along the cell axes, the principal directions the true-triaxial
    // paths control (Eq. 17); the small shear stresses of a finite sample are left out.
    sp.i2 = (sp.sigma - Vec3::Constant(sp.p)).norm();
    sp.lode_deg =
        std::atan2((sp.sigma[1] - sp.sigma[2]) / std::sqrt(3.0), sp.sigma[0] - sp.p) * 180 / pi;
    const double s13 = sp.sigma[0] - sp.sigma[2];
    sp.b = std::abs(s13) > 1e-9 * std::abs(sp.p) ? (sp.sigma[1] - sp.sigma[2]) / s13 : 0.0;
    sp.n = porosity(s);
    sp.e = sp.n / (1 - sp.n);
    const Connectivity c = connectivity(s);
    sp.z = c.z;
    sp.zm = c.z_m;
    const double smax = sp.sigma.maxCoeff(), smin = sp.sigma.minCoeff();
    sp.phi_mob_deg = smax + smin > 0 ? std::asin((smax - smin) / (smax + smin)) * 180 / pi : 0.0;
    sp.inertial = inertial_number(s, reference_rate);
    sp.unbalanced = unbalanced_force_ratio(s);
    return sp;
}

const std::vector<std::string>& test_columns() {
    static const std::vector<std::string> cols = {
        "time",    "eps1",        "eps2",     "eps3",       "eps_v",   "s1_kPa", "s2_kPa", "s3_kPa",
        "p_kPa",   "q_kPa",       "I2_kPa",   "lode_deg",   "b",       "e",      "n",      "z",
        "zm",      "phi_mob_deg", "inertial", "unbalanced", "du_kPa",  "cycle",  "dev_x",  "dev_y",
        "s23_kPa", "s13_kPa",     "s12_kPa",  "gamma23",    "gamma13", "gamma12"};
    return cols;
}

std::vector<double> test_row(const StatePoint& sp, double du, double cycle) {
    const Vec3 dev = sp.eps - Vec3::Constant(sp.eps_v / 3);
    return {sp.time,
            sp.eps[0],
            sp.eps[1],
            sp.eps[2],
            sp.eps_v,
            sp.sigma[0] / 1e3,
            sp.sigma[1] / 1e3,
            sp.sigma[2] / 1e3,
            sp.p / 1e3,
            sp.q / 1e3,
            sp.i2 / 1e3,
            sp.lode_deg,
            sp.b,
            sp.e,
            sp.n,
            sp.z,
            sp.zm,
            sp.phi_mob_deg,
            sp.inertial,
            sp.unbalanced,
            du / 1e3,
            cycle,
            std::sqrt(1.5) * dev[0],
            (sp.eps[1] - sp.eps[2]) / std::sqrt(2.0),
            sp.tau[0] / 1e3,
            sp.tau[1] / 1e3,
            sp.tau[2] / 1e3,
            sp.gamma[0],
            sp.gamma[1],
            sp.gamma[2]};
}

} // namespace vsl::jobs
