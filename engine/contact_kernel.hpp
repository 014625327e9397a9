#pragma once
// The contact law of Sibille et al. (2021), Eqs. 1-12, as one inline pass over the pair list.
// Features are template parameters (after LAMMPS' eval<EVFLAG,...> and MercuryDPM's species):
// a scene without rolling, stress-dependent friction, adhesion or energy tracking compiles a
// kernel without them. The kernel is chosen once per parameter change, never per contact.
#include "engine/parallel.hpp"
#include "engine/scene.hpp"

#include <algorithm>
#include <cmath>

namespace vsl {

namespace detail {

/// Carries a history vector (tangential force or rolling moment) to the new contact frame:
/// projected onto the new tangent plane, turned by the mean spin about the normal, and given
/// back its magnitude, so that a rigid-body rotation of the pair leaves it unchanged in size.
inline Vec3 rotate_history(const Vec3& v, const Vec3& n, double twist) {
    const double m2 = v.squaredNorm();
    if (m2 == 0) return Vec3::Zero();
    Vec3 p = v - v.dot(n) * n;
    p += twist * n.cross(p);
    const double p2 = p.squaredNorm();
    return p2 > 0 ? Vec3(p * std::sqrt(m2 / p2)) : Vec3::Zero();
}

/// Eq. 4 with the contact normal stress of Eqs. 5-6.
inline double friction_eq4(double fn, double r_mean, double mu_min, double mu_max,
                           double inv_sigma_ref) {
    const double sigma_c = std::abs(fn) / (pi * r_mean * r_mean);
    return mu_min + (mu_max - mu_min) / (sigma_c * inv_sigma_ref + 1.0);
}

} // namespace detail

template <bool Rolling, bool Eq4, bool Adhesion, bool Energy>
void compute_forces_kernel(Scene& s) {
    Particles& P = s.particles;
    ContactList& C = s.contacts;
    const auto shifts = s.cell.shift_vectors();
    const Mat3 L = s.cell.vel_grad;
    const double dt = s.dt_;
    const ContactParams& cp = s.contact_;
    const double young = cp.young_c, alpha_t = cp.alpha_t, alpha_r = cp.alpha_r;
    const double mu_const = cp.constant_friction(), mu_min = cp.mu_min, mu_max = cp.mu_max;
    const double inv_sigma_ref = 1.0 / cp.sigma_c_ref, eta_r = cp.eta_r;
    const double sigma_a = cp.sigma_adhesion;

    auto& blocks = s.contact_blocks_;
    blocks.assign(block_count(C.size()), ContactBlockSums{});

    for_blocks(
        C.size(), s.integrator_.threads, [&](std::size_t b, std::size_t begin, std::size_t end) {
            ContactBlockSums acc;
            for (std::size_t c = begin; c < end; ++c) {
                const Index i = C.i[c], j = C.j[c];
                const double ri = P.radius[i], rj = P.radius[j];
                const double rsum = ri + rj;
                const Vec3 d = P.pos[j] - P.pos[i] + shifts[C.shift[c]];
                const double dist2 = d.squaredNorm();
                // A contact forms on overlap only; an adhesive one may then stretch (Eq. 11).
                if (!C.touching[c] && dist2 >= rsum * rsum) {
                    C.force[c].setZero();
                    C.torque_i[c].setZero();
                    C.torque_j[c].setZero();
                    continue;
                }
                const double dist = std::sqrt(dist2);
                const Vec3 n = d / dist;
                const double delta = rsum - dist;
                const double r_min = std::min(ri, rj);
                const double r_mean = 2.0 * ri * rj / rsum; // Eq. 6
                const double kn = young * r_mean;           // Eq. 9
                const double kt = alpha_t * kn;             // Eq. 9
                const double fn = kn * delta;               // Eq. 1, compressive positive
                double f_adh = 0;
                if constexpr (Adhesion) f_adh = sigma_a * r_min * r_min; // Eq. 10
                if (delta < 0 && !(Adhesion && fn > -f_adh)) {           // Eq. 11
                    if constexpr (Energy) {
                        double e = 0.5 * fn * fn / kn + 0.5 * C.ft[c].squaredNorm() / kt;
                        if constexpr (Rolling)
                            e += 0.5 * C.mr[c].squaredNorm() / (alpha_r * ri * rj * kt);
                        acc.broken += e;
                    }
                    C.touching[c] = 0;
                    C.ft[c].setZero();
                    if constexpr (Rolling) C.mr[c].setZero();
                    C.force[c].setZero();
                    C.torque_i[c].setZero();
                    C.torque_j[c].setZero();
                    continue;
                }
                C.touching[c] = 1;

                // Relative velocity of j's contact point with respect to i's, the affine part L d
                // included so that pairs across a cell face see the cell's deformation.
                const double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
                const Vec3& wi = P.angvel[i];
                const Vec3& wj = P.angvel[j];
                const Vec3 vrel = P.vel[j] - P.vel[i] + L * d - (ai * wi + aj * wj).cross(n);
                const Vec3 vt = vrel - vrel.dot(n) * n;
                const double twist = 0.5 * (wi + wj).dot(n) * dt;

                // Eq. 2: incremental tangential spring in the rotated frame.
                Vec3 ft = detail::rotate_history(C.ft[c], n, twist) + (kt * dt) * vt;
                // Eq. 3 with mu constant or from Eq. 4; Eq. 12 adds the adhesive shear strength.
                double mu;
                if constexpr (Eq4)
                    mu = detail::friction_eq4(fn, r_mean, mu_min, mu_max, inv_sigma_ref);
                else
                    mu = mu_const;
                const double limit = std::max(0.0, mu * fn + f_adh);
                const double ft2 = ft.squaredNorm();
                if (ft2 > limit * limit) {
                    const double ft_norm = std::sqrt(ft2);
                    // Energy lost to sliding: stored before plus the work of the rotated force over
                    // the increment, minus stored after, i.e. (|trial|^2 - limit^2)/2kt -
                    // kt|du|^2/2. Exact for steady sliding and for a limit that drops (Eq. 4, a
                    // change of mu).
                    if constexpr (Energy)
                        acc.sliding += 0.5 * (ft2 - limit * limit) / kt -
                                       0.5 * kt * dt * dt * vt.squaredNorm();
                    ft *= limit / ft_norm;
                }
                C.ft[c] = ft;

                const Vec3 f = -fn * n + ft; // on i
                const Vec3 nxft = n.cross(ft);
                Vec3 ti = ai * nxft, tj = aj * nxft;
                if constexpr (Rolling) {
                    // Eq. 7: rolling moment from the relative rotation, twist excluded (the model
                    // has no twisting resistance); Eq. 8: plastic cap.
                    const double kr = alpha_r * ri * rj * kt; // Eq. 9
                    Vec3 dtheta = (wj - wi) * dt;
                    dtheta -= dtheta.dot(n) * n;
                    Vec3 mr = detail::rotate_history(C.mr[c], n, twist) + kr * dtheta;
                    const double m_limit = std::abs(fn) * eta_r * r_min;
                    const double m2 = mr.squaredNorm();
                    if (m2 > m_limit * m_limit) {
                        const double m_norm = std::sqrt(m2);
                        if constexpr (Energy)
                            acc.rolling += 0.5 * (m2 - m_limit * m_limit) / kr -
                                           0.5 * kr * dtheta.squaredNorm();
                        mr *= m_limit / m_norm;
                    }
                    C.mr[c] = mr;
                    ti += mr;
                    tj -= mr;
                }
                C.force[c] = f;
                C.torque_i[c] = ti;
                C.torque_j[c] = tj;
                acc.stress.noalias() -= f * d.transpose(); // force on j (x) branch: Love-Weber
                acc.max_overlap = std::max(acc.max_overlap, delta / r_mean);
            }
            blocks[b] = acc;
        });

    StepSums sums;
    for (const auto& b : blocks) {
        sums.stress_sum += b.stress;
        sums.max_overlap_ratio = std::max(sums.max_overlap_ratio, b.max_overlap);
        s.energy.sliding += b.sliding;
        s.energy.rolling += b.rolling;
        s.energy.broken += b.broken;
    }
    s.sums_ = sums;
}

} // namespace vsl
