// Critical time step of the central-difference (leapfrog) scheme. For a linear system the step
// is stable while dt < 2 / omega_max; Gershgorin's theorem bounds omega_max^2 per particle by
// (diagonal + off-diagonal stiffness) / mass, i.e. 2 sum_c k / m for springs between particles.
// The same is done for rotations, where the rolling spring (kr = alpha_r R1 R2 kt, Eq. 9) with
// the paper's alpha_r = 5 is stiffer than the normal one; the tangential spring adds kt a^2.
// For two equal spheres the bound is exact, so the estimate is tight, not merely safe.
// Every pair of the Verlet list counts, touching or not: the step is refreshed at rebuilds only,
// and a pair inside the skin may close before the next one (a compressed cloud gains several
// contacts per particle between rebuilds; counting only touching pairs there creates energy).
#include "engine/scene.hpp"

#include <cmath>
#include <limits>

namespace vsl {

double Scene::critical_time_step() const {
    const Particles& P = particles;
    const std::size_t n = P.size();
    const ContactParams& cp = contact_;
    const bool rolling = cp.rolling();
    std::vector<double> kt_sum(n, 0.0), kr_sum(n, 0.0);
    for (std::size_t c = 0; c < contacts.size(); ++c) {
        const Index i = contacts.i[c], j = contacts.j[c];
        const double ri = P.radius[i], rj = P.radius[j];
        const double kn = cp.young_c * 2 * ri * rj / (ri + rj);
        const double kt = cp.alpha_t * kn;
        const double kr = rolling ? cp.alpha_r * ri * rj * kt : 0.0;
        kt_sum[i] += 2 * std::max(kn, kt);
        kt_sum[j] += 2 * std::max(kn, kt);
        kr_sum[i] += 2 * (kr + kt * ri * ri);
        kr_sum[j] += 2 * (kr + kt * rj * rj);
    }
    double dt = std::numeric_limits<double>::infinity();
    for (std::size_t p = 0; p < n; ++p) {
        // A particle without contacts yet is given one contact with an equal sphere, so that a
        // loose cloud gets the step it will need at its first collision.
        const double r = P.radius[p];
        const double kn_self = cp.young_c * r;
        const double kt_self = cp.alpha_t * kn_self;
        const double kr_self = rolling ? cp.alpha_r * r * r * kt_self : 0.0;
        const double kt_p = std::max(kt_sum[p], 2 * std::max(kn_self, kt_self));
        const double kr_p = std::max(kr_sum[p], 2 * (kr_self + kt_self * r * r));
        const double w2 = std::max(kt_p * P.inv_mass[p], kr_p * P.inv_inertia[p]);
        dt = std::min(dt, 2.0 / std::sqrt(w2));
    }
    return dt;
}

} // namespace vsl
