// The particle update of Scene::integrate (MotionKernel) for one instruction set, a pack of
// particles at a time. Included by kernel/body.hpp once per instruction set: no include guard
// on purpose.

namespace vsl {

namespace VSL_KERNEL_NS {

/// A matrix times a vector in Eigen's order: (x0 + x1) + x2 in rows 0 and 1 and
/// x0 + (x1 + x2) in row 2 (one SSE2 packet for the first two rows, a scalar reduction for
/// the last), as the Eigen code this replaced.
template <class T>
inline V3<T> times(const double (&a)[3][3], const V3<T>& x) {
    return {(a[0][0] * x.x + a[0][1] * x.y) + a[0][2] * x.z,
            (a[1][0] * x.x + a[1][1] * x.y) + a[1][2] * x.z,
            a[2][0] * x.x + (a[2][1] * x.y + a[2][2] * x.z)};
}

/// What one particle's (or one pack of particles') update gives back to the block sums.
template <class T>
struct MotionSums {
    T drift2, move2, kinetic_work, damping;
};

/// The update of a particle (T = double) or of `lanes` of them (T = Pd), by the same IEEE
/// operations in the same order either way.
template <bool Energy, class T>
inline MotionSums<T> move(const MotionStep& u, V3<T>& x, V3<T>& v, V3<T>& w, V3<T>& drift,
                          const V3<T>& f, const V3<T>& t, T inv_mass, T inv_inertia) {
    const double h = u.h, cd = u.damping;
    MotionSums<T> sums{};
    // Cundall's local non-viscous damping on the fluctuating motion: each component of the
    // force is reduced when it accelerates the particle and raised when it brakes it.
    const V3<T> fd{f.x - cd * abs_of(f.x) * sign_of(v.x), f.y - cd * abs_of(f.y) * sign_of(v.y),
                   f.z - cd * abs_of(f.z) * sign_of(v.z)};
    const V3<T> td{t.x - cd * abs_of(t.x) * sign_of(w.x), t.y - cd * abs_of(t.y) * sign_of(w.y),
                   t.z - cd * abs_of(t.z) * sign_of(w.z)};
    const V3<T> lv = times(u.l, v);
    if constexpr (Energy) sums.kinetic_work = h * dot(v, lv) / inv_mass;
    // Fluctuating velocity in the deforming cell: dv/dt = F/m - L v.
    const T hii = h * inv_inertia;
    v = {v.x + h * (inv_mass * fd.x - lv.x), v.y + h * (inv_mass * fd.y - lv.y),
         v.z + h * (inv_mass * fd.z - lv.z)};
    w = {w.x + hii * td.x, w.y + hii * td.y, w.z + hii * td.z};
    // Work of the damping force over the step: the position advances with the new velocity,
    // so that is the displacement the force acts along.
    if constexpr (Energy) sums.damping = h * (dot(f - fd, v) + dot(t - td, w));
    const V3<T> mx = times(u.m, x);
    x = {mx.x + h * v.x, mx.y + h * v.y, mx.z + h * v.z};
    const V3<T> move{h * v.x, h * v.y, h * v.z};
    drift = drift + move;
    sums.drift2 = dot(drift, drift);
    sums.move2 = dot(move, move);
    return sums;
}

} // namespace VSL_KERNEL_NS

/// The particle update of Scene::integrate for the particles [begin, end), after their forces
/// and torques were gathered: `lanes` particles at a time, their x y z records turned into
/// packs of x, y and z and back by shuffles. The energy sums of a pack are added lane by lane,
/// that is in particle order, as the one-particle loop adds them: the same sums either way.
template <>
struct MotionKernel<VSL_KERNEL_LANES> {
    template <bool Energy>
    static ParticleBlockSums update(const MotionStep& u, std::size_t begin, std::size_t end) {
        namespace detail = VSL_KERNEL_NS;
        constexpr int W = detail::lanes;
        ParticleBlockSums acc;
        std::size_t p = begin;
        for (; p + W <= end; p += W) {
            const std::size_t q = 3 * p;
            detail::PV x = detail::load_records(u.pos + q), v = detail::load_records(u.vel + q),
                       w = detail::load_records(u.angvel + q),
                       drift = detail::load_records(u.drift + q);
            const detail::PV f = detail::load_records(u.force + q),
                             t = detail::load_records(u.torque + q);
            const auto sums =
                detail::move<Energy>(u, x, v, w, drift, f, t, detail::load(u.inv_mass + p),
                                     detail::load(u.inv_inertia + p));
            detail::store_records(u.pos + q, x);
            detail::store_records(u.vel + q, v);
            detail::store_records(u.angvel + q, w);
            detail::store_records(u.drift + q, drift);
            for (int l = 0; l < W; ++l) {
                acc.max_drift2 = std::max(acc.max_drift2, sums.drift2[l]);
                acc.max_move2 = std::max(acc.max_move2, sums.move2[l]);
                if constexpr (Energy) {
                    acc.kinetic_work -= sums.kinetic_work[l];
                    acc.damping += sums.damping[l];
                }
            }
        }
        for (; p < end; ++p) {
            const std::size_t q = 3 * p;
            auto x = detail::load_records_1(u.pos + q), v = detail::load_records_1(u.vel + q),
                 w = detail::load_records_1(u.angvel + q),
                 drift = detail::load_records_1(u.drift + q);
            const auto sums = detail::move<Energy>(
                u, x, v, w, drift, detail::load_records_1(u.force + q),
                detail::load_records_1(u.torque + q), u.inv_mass[p], u.inv_inertia[p]);
            detail::store_records_1(u.pos + q, x);
            detail::store_records_1(u.vel + q, v);
            detail::store_records_1(u.angvel + q, w);
            detail::store_records_1(u.drift + q, drift);
            acc.max_drift2 = std::max(acc.max_drift2, sums.drift2);
            acc.max_move2 = std::max(acc.max_move2, sums.move2);
            acc.kinetic_work -= sums.kinetic_work;
            acc.damping += sums.damping;
        }
        return acc;
    }
};

} // namespace vsl
