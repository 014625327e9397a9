// The body of the contact kernel for one pack width, included by contact_kernel.hpp once per
// instruction set with VSL_KERNEL_LANES (doubles per pack) and VSL_KERNEL_NS (a namespace for
// its helpers) defined, and, for a wider set, inside a #pragma GCC target region: every function
// defined here is compiled for that set, while the Eigen and library code it calls keeps the
// default one. No include guard on purpose.

namespace vsl {

namespace VSL_KERNEL_NS {

constexpr int lanes = VSL_KERNEL_LANES;
/// A pack of `lanes` doubles and the matching comparison mask (all ones or all zeros per lane).
using Pd = double __attribute__((vector_size(8 * lanes)));
using Pm = std::int64_t __attribute__((vector_size(8 * lanes)));

inline Pd splat(double x) {
    return Pd{} + x;
}
inline Pd psqrt(Pd x) {
#if VSL_KERNEL_LANES == 8
    return _mm512_sqrt_pd(x);
#elif VSL_KERNEL_LANES == 4
    return _mm256_sqrt_pd(x);
#else
    return _mm_sqrt_pd(x);
#endif
}
/// |x| by clearing the sign bit, as std::abs (|-0| = +0).
inline Pd pabs(Pd x) {
    return (Pd)((Pm)x & (Pm{} + 0x7fffffffffffffffLL));
}
/// m ? a : b per lane.
inline Pd select(Pm m, Pd a, Pd b) {
    return (Pd)(((Pm)a & m) | ((Pm)b & ~m));
}
/// Whether any lane, or every lane, of a mask is set.
inline int lane_bits(Pm m) {
#if VSL_KERNEL_LANES == 8
    return _mm512_movepi64_mask((__m512i)m);
#elif VSL_KERNEL_LANES == 4
    return _mm256_movemask_pd((__m256d)m);
#else
    return _mm_movemask_pd((__m128d)m);
#endif
}
inline bool any(Pm m) {
    return lane_bits(m) != 0;
}
inline bool all(Pm m) {
    return lane_bits(m) == (1 << lanes) - 1;
}
/// std::min(a, b) = (b < a ? b : a) and std::max(0.0, a) = (0 < a ? a : 0) lane by lane, NaN
/// and signed zeros included: MINPD/MAXPD return their second operand unless the first wins.
inline Pd pmin_of(Pd a, Pd b) { // std::min(a, b)
#if VSL_KERNEL_LANES == 8
    return _mm512_min_pd(b, a);
#elif VSL_KERNEL_LANES == 4
    return _mm256_min_pd(b, a);
#else
    return _mm_min_pd(b, a);
#endif
}
inline Pd pmax0(Pd a) { // std::max(0.0, a)
#if VSL_KERNEL_LANES == 8
    return _mm512_max_pd(a, Pd{});
#elif VSL_KERNEL_LANES == 4
    return _mm256_max_pd(a, Pd{});
#else
    return _mm_max_pd(a, Pd{});
#endif
}

/// std::max(a, b) = (a < b ? b : a) lane by lane.
inline Pd pmax_of(Pd a, Pd b) {
    return select(a < b, b, a);
}
/// 0, 1, ..., lanes - 1.
inline Pm lane_index() {
    Pm m{};
    for (int l = 0; l < lanes; ++l) m[l] = l;
    return m;
}

/// Three coordinates, each a double or a pack.
template <class T>
struct V3 {
    T x, y, z;
};
template <class T>
inline V3<T> operator+(const V3<T>& a, const V3<T>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
inline V3<T> operator-(const V3<T>& a, const V3<T>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
inline V3<T> operator*(T s, const V3<T>& a) {
    return {s * a.x, s * a.y, s * a.z};
}
/// Sums x, y, z from left to right, as Eigen's dot() and squaredNorm() on a Vec3.
template <class T>
inline T dot(const V3<T>& a, const V3<T>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
inline V3<T> cross(const V3<T>& a, const V3<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

using PV = V3<Pd>;
/// Carries a history vector (tangential force or rolling moment) to the new contact frame:
/// projected onto the new tangent plane, turned by the mean spin about the normal, and given
/// back its magnitude, so that a rigid-body rotation of the pair leaves it unchanged in size.
/// Lanes with a zero vector (or a degenerate projection) give zero.
inline PV rotate_history(const PV& v, const PV& n, Pd twist) {
    const Pd m2 = dot(v, v);
    PV p = v - dot(v, n) * n;
    p = p + twist * cross(n, p);
    const Pd p2 = dot(p, p);
    const Pm keep = (m2 != 0) & (p2 > 0);
    const Pd scale = psqrt(m2 / p2);
    if (all(keep)) return scale * p;
    const Pd zero{};
    return {select(keep, scale * p.x, zero), select(keep, scale * p.y, zero),
            select(keep, scale * p.z, zero)};
}

inline double abs_of(double x) {
    return std::abs(x);
}
inline Pd abs_of(Pd x) {
    return pabs(x);
}

/// Eq. 4 from the ratio sigma_c / sigma_c^R of the contact normal stress (Eqs. 5-6) to its
/// reference, for a double or a pack of them.
template <class T>
inline T friction_eq4(T stress_ratio, double mu_min, double mu_max) {
    return mu_min + (mu_max - mu_min) / (stress_ratio + 1.0);
}

/// A pair's geometry and constants, as pass 1 finds them. `from` is the slot that held the
/// contact's history before this step, -1 for a contact that forms.
struct Entry {
    double dx, dy, dz, dist2, ri, rj, r_mean;
    Index c, i, j, from;
};
/// The branch vector from particle i to the image of j (j's position plus the cell shift), and
/// its squared length.
struct Branch {
    double dx, dy, dz, dist2;
};
inline Branch branch(const Vec3& pi, const Vec3& pj, const Vec3& shift) {
    const double dx = pj[0] - pi[0] + shift[0], dy = pj[1] - pi[1] + shift[1],
                 dz = pj[2] - pi[2] + shift[2];
    return {dx, dy, dz, dx * dx + dy * dy + dz * dz};
}
/// Touching contacts of one block, packed by the first pass (structure of arrays, padded to a
/// whole number of packs by repeating the last entry). Their particles and radii are read by
/// slot (ContactList::slot_i ...), which matches the list once the slots have moved; `c` is
/// filled only when they move.
struct ActiveList {
    static constexpr std::size_t capacity = block_size + lanes;
    alignas(64) double dx[capacity], dy[capacity], dz[capacity], dist2[capacity];
    alignas(64) Index c[capacity], from[capacity];
    /// The velocities and spins of each contact's particles, component by component (rows
    /// vi x y z, vj, wi, wj), for pass 2 to load a pack at a time; see copy_motion.
    alignas(64) double motion[12][capacity];
    std::size_t size = 0;

    void put(std::size_t k, const Entry& e) {
        dx[k] = e.dx;
        dy[k] = e.dy;
        dz[k] = e.dz;
        dist2[k] = e.dist2;
        c[k] = e.c;
        from[k] = e.from;
    }
    Entry at(std::size_t k) const {
        return {dx[k], dy[k], dz[k], dist2[k], 0, 0, 0, c[k], 0, 0, from[k]};
    }
    /// Takes contacts that formed (in pair order) into the first n entries, in pair order:
    /// merged from the back, in place, so that only the entries after the first one formed
    /// move.
    std::size_t merge(std::size_t n, const std::vector<Entry>& formed) {
        std::size_t out = n + formed.size(), p = n, q = formed.size();
        while (q > 0) {
            if (p > 0 && c[p - 1] > formed[q - 1].c)
                put(--out, at(--p));
            else
                put(--out, formed[--q]);
        }
        return n + formed.size();
    }
};

#if VSL_KERNEL_LANES >= 4
/// The records rec[idx[0..3]] as an x, a y and a z pack: each record's three doubles in one
/// masked load (the fourth lane is not read, so an array's last record is safe), turned by two
/// unpacks and two lane swaps.
/// Four doubles, as __m256d without its may_alias attribute, which a template argument drops.
using P4 = double __attribute__((vector_size(32)));
template <class I>
inline V3<P4> load_xyz4(const Vec3* rec, const I* idx) {
    const __m256i first3 = _mm256_setr_epi64x(-1, -1, -1, 0);
    const __m256d r0 = _mm256_maskload_pd(rec[idx[0]].data(), first3);
    const __m256d r1 = _mm256_maskload_pd(rec[idx[1]].data(), first3);
    const __m256d r2 = _mm256_maskload_pd(rec[idx[2]].data(), first3);
    const __m256d r3 = _mm256_maskload_pd(rec[idx[3]].data(), first3);
    const __m256d xz01 = _mm256_unpacklo_pd(r0, r1), y01 = _mm256_unpackhi_pd(r0, r1);
    const __m256d xz23 = _mm256_unpacklo_pd(r2, r3), y23 = _mm256_unpackhi_pd(r2, r3);
    return {_mm256_permute2f128_pd(xz01, xz23, 0x20), _mm256_permute2f128_pd(y01, y23, 0x20),
            _mm256_permute2f128_pd(xz01, xz23, 0x31)};
}
#endif

/// Fills a.motion for the first n slots from base (the slots in their final places), long
/// before pass 2 reads them back a pack at a time. Measured against AVX-512 gathers in pass 2,
/// which cost more.
///
/// With AVX2 (and AVX-512, which implies it) four contacts at a time (load_xyz4) and three
/// stores instead of twelve. Against one double at a time, on Zen 3: kernel/integrate 0.956,
/// lower in 15 of 16 paired rounds (bench/ab_pinned.sh).
inline void copy_motion(ActiveList& a, std::size_t n, std::size_t base, const Index* slot_i,
                        const Index* slot_j, const Vec3* vel, const Vec3* angvel) {
    std::size_t k = 0;
#if VSL_KERNEL_LANES >= 4
    const Index* const who[4] = {slot_i + base, slot_j + base, slot_i + base, slot_j + base};
    const Vec3* const from[4] = {vel, vel, angvel, angvel};
    for (; k + 4 <= n; k += 4)
        for (int v = 0; v < 4; ++v) {
            const V3<P4> m = load_xyz4(from[v], who[v] + k);
            _mm256_store_pd(a.motion[3 * v] + k, m.x);
            _mm256_store_pd(a.motion[3 * v + 1] + k, m.y);
            _mm256_store_pd(a.motion[3 * v + 2] + k, m.z);
        }
#endif
    for (; k < n; ++k) {
        const Vec3* const from[4] = {vel + slot_i[base + k], vel + slot_j[base + k],
                                     angvel + slot_i[base + k], angvel + slot_j[base + k]};
        for (int v = 0; v < 4; ++v)
            for (int q = 0; q < 3; ++q) a.motion[3 * v + q][k] = (*from[v])[q];
    }
}

inline Pd load(const double* p) {
    Pd v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void store(double* p, Pd v) {
    std::memcpy(p, &v, sizeof v);
}
/// The rows `row`, `row` + 1, `row` + 2 of `lanes` slots from s0 (a multiple of `lanes`).
inline PV load_rows(const double* rows, std::size_t s0, int row) {
    return {load(rows + history_at(s0, row)), load(rows + history_at(s0, row + 1)),
            load(rows + history_at(s0, row + 2))};
}
inline void store_rows(double* rows, std::size_t s0, int row, const PV& v) {
    store(rows + history_at(s0, row), v.x);
    store(rows + history_at(s0, row + 1), v.y);
    store(rows + history_at(s0, row + 2), v.z);
}
inline void store_outputs(double* rows, std::size_t s0, int row, const PV& v) {
    store(rows + output_at(s0, row), v.x);
    store(rows + output_at(s0, row + 1), v.y);
    store(rows + output_at(s0, row + 2), v.z);
}

/// After contacts of a block formed or opened: moves its history to the new slots (the
/// touching contacts in pair order from the block's first slot), from the first slot that
/// changes; a formed contact starts at zero. Returns that slot's place in the block.
///
/// In place: old and new slots are both in pair order, so a contact moves down when more
/// contacts opened than formed before it and up otherwise. Those that move down go first, in
/// order (each reads a slot above every slot written so far), those that move up then go in
/// reverse order (each reads a slot below those written), and the formed ones are zeroed last.
inline std::size_t move_history(double* rows, std::size_t base, const ActiveList& a) {
    std::size_t first = 0;
    while (first < a.size && a.from[first] == static_cast<Index>(base + first)) ++first;
    const auto copy = [&](std::size_t k) {
        const auto from = static_cast<std::size_t>(a.from[k]);
        for (int r = 0; r < history_rows; ++r)
            rows[history_at(base + k, r)] = rows[history_at(from, r)];
    };
    for (std::size_t k = first; k < a.size; ++k)
        if (a.from[k] > static_cast<Index>(base + k)) copy(k);
    for (std::size_t k = a.size; k-- > first;)
        if (a.from[k] >= 0 && a.from[k] < static_cast<Index>(base + k)) copy(k);
    for (std::size_t k = first; k < a.size; ++k)
        if (a.from[k] < 0)
            for (int r = 0; r < history_rows; ++r) rows[history_at(base + k, r)] = 0.0;
    return first;
}
inline Vec3 history_vec(const double* rows, Index slot, int row) {
    if (slot < 0) return Vec3::Zero();
    const auto s = static_cast<std::size_t>(slot);
    return {rows[history_at(s, row)], rows[history_at(s, row + 1)], rows[history_at(s, row + 2)]};
}

} // namespace VSL_KERNEL_NS

template <>
struct ContactKernel<VSL_KERNEL_LANES> {
    template <bool Rolling, bool Eq4, bool Adhesion, bool Energy>
    static void compute_forces(Scene& s, bool skip_by_deadline) {
        namespace detail = VSL_KERNEL_NS;
        using detail::Pd;
        using detail::Pm;
        using detail::PV;
        constexpr int W = detail::lanes;
        Particles& P = s.particles;
        ContactList& C = s.contacts;
        const auto shifts = s.cell.shift_vectors();

        auto& blocks = s.contact_blocks_;
        const std::size_t nb = block_count(C.size());
        // The cost of a block, for the threads' shares: its touching contacts (the law), and a
        // little for its pairs apart (mostly skipped by their deadlines). Counts that change
        // only when contacts form or open keep the shares, and so each thread's data, from
        // moving between threads step after step, which costs more than a small imbalance
        // when the threads' CPUs are far apart.
        auto& cost = s.contact_cost_;
        cost.resize(nb);
        for (std::size_t b = 0; b < nb; ++b) cost[b] = C.slot_count[b] + 0.2 * C.apart_count[b];
        blocks.assign(nb, ContactBlockSums{});
        // Contacts that form are listed here, block b in its own range of pairs, so that the
        // gather's lists of touching pairs can take them in after the pass.
        auto& formed = s.formed_;
        formed.resize(C.size());
        const double affine_sum_exp = std::exp(s.affine_sum_);

        for_blocks(
            C.size(), s.integrator_.threads,
            [&](std::size_t b, std::size_t begin, std::size_t) {
                // The law's constants and the arrays as locals of the block: a byte or a double
                // stored in the loop may alias anything captured as far as the compiler knows,
                // and it would reload them for each pair.
                const Mat3 L = s.cell.vel_grad;
                const double dt = s.dt_;
                const ContactParams& cp = s.contact_;
                const double young = cp.young_c, alpha_t = cp.alpha_t, alpha_r = cp.alpha_r;
                const double mu_const = cp.constant_friction(), mu_min = cp.mu_min,
                             mu_max = cp.mu_max;
                // sigma_c / sigma_c^R = |fn| / (pi R_mean^2 sigma_c^R) (Eqs. 5-6) with fn =
                // Ec R_mean delta (Eqs. 1, 9): the overlap ratio delta / R_mean times this.
                const double stress_per_overlap = young / (pi * cp.sigma_c_ref), eta_r = cp.eta_r;
                const double sigma_a = cp.sigma_adhesion;
                const Index* const pair_i = C.i.data();
                const Index* const pair_j = C.j.data();
                const std::uint8_t* const pair_shift = C.shift.data();
                std::uint8_t* const touching = C.touching.data();
                const double* const r_mean_c = C.r_mean.data();
                double* const hist = C.history.data();
                double* const out = C.outputs.data();
                const std::size_t base = b * slot_stride;
                bool moved = false; // a contact formed or opened: the slots move
                const Vec3* const shift_vec = shifts.data();
                const Vec3* const pos = P.pos.data();
                const Vec3* const vel = P.vel.data();
                const Vec3* const angvel = P.angvel.data();
                const double* const radius = P.radius.data();
                Index* const formed_at = formed.data();
                ContactBlockSums acc;
                acc.begin = begin;
                detail::ActiveList a;

                // Pass 1: contact test; contacts that open or form; the list of touching ones.
                // A contact forms on overlap only; an adhesive one may then stretch (Eq. 11).
                // Whether a pair at or beyond contact (delta < 0) opens (Eq. 11): then it is
                // taken out, with the elastic energy it stored counted as lost.
                const auto opens = [&](const detail::Entry& e, double delta) {
                    const double kn = young * e.r_mean; // Eq. 9
                    const double fn = kn * delta;       // Eq. 1
                    const double r_min = std::min(e.ri, e.rj);
                    double f_adh = 0;
                    if constexpr (Adhesion) f_adh = sigma_a * r_min * r_min; // Eq. 10
                    if (Adhesion && fn > -f_adh) return false;               // Eq. 11
                    if constexpr (Energy) {
                        const double kt = alpha_t * kn;
                        double en = 0.5 * fn * fn / kn +
                                    0.5 * detail::history_vec(hist, e.from, 0).squaredNorm() / kt;
                        if constexpr (Rolling)
                            en += 0.5 * detail::history_vec(hist, e.from, 3).squaredNorm() /
                                  (alpha_r * e.ri * e.rj * kt);
                        acc.broken += en;
                    }
                    C.leave(static_cast<std::size_t>(e.c));
                    return true;
                };
                // The touching contacts, from their slots (pair order). One that stays below
                // the bound keeps delta > 0: sqrt(dist2), rounded, is below rsum (the margin is
                // millions of times the rounding of either side), so its distance waits for
                // pass 2, a pack at a time; one above it may open.
                constexpr double stays_below = 1 - 1e-9; // of rsum^2: the bound on dist2
                std::size_t listed = 0; // a local: as a member of `a` it went through memory
                const std::size_t was_touching = static_cast<std::size_t>(C.slot_count[b]);
                const Index* const slot_i = C.slot_i.data();
                const Index* const slot_j = C.slot_j.data();
                const std::uint8_t* const slot_shift = C.slot_shift.data();
                const double* const slot_ri = C.slot_ri.data();
                const double* const slot_rj = C.slot_rj.data();
                const double* const slot_r_mean = C.slot_r_mean.data();
                const auto visit = [&](std::size_t k) {
                    const std::size_t s = base + k;
                    const auto [dx, dy, dz, dist2] =
                        detail::branch(pos[slot_i[s]], pos[slot_j[s]], shift_vec[slot_shift[s]]);
                    const double rsum = slot_ri[s] + slot_rj[s];
                    if (!(dist2 < rsum * rsum * stays_below)) {
                        const double delta = rsum - std::sqrt(dist2);
                        if (delta < 0) {
                            const detail::Entry e{dx,
                                                  dy,
                                                  dz,
                                                  dist2,
                                                  slot_ri[s],
                                                  slot_rj[s],
                                                  slot_r_mean[s],
                                                  C.slot_pair[s],
                                                  slot_i[s],
                                                  slot_j[s],
                                                  static_cast<Index>(s)};
                            if (opens(e, delta)) {
                                moved = true;
                                return;
                            }
                        }
                    }
                    a.dx[listed] = dx;
                    a.dy[listed] = dy;
                    a.dz[listed] = dz;
                    a.dist2[listed] = dist2;
                    a.from[listed] = static_cast<Index>(s);
                    ++listed;
                };
                std::size_t k = 0;
#if VSL_KERNEL_LANES >= 4
                // Four at a time, by the same operations as branch() lane by lane; four that all
                // stay below the bound (nearly always) go to the list at once, the others one by
                // one.
                for (; k + 4 <= was_touching; k += 4) {
                    const std::size_t s = base + k;
                    // As branch(): (pj - pi) + shift, and x, y, z summed left to right.
                    const detail::V3<detail::P4> d =
                        (detail::load_xyz4(pos, slot_j + s) - detail::load_xyz4(pos, slot_i + s)) +
                        detail::load_xyz4(shift_vec, slot_shift + s);
                    const detail::P4 dist2 = detail::dot(d, d);
                    const detail::P4 rsum =
                        _mm256_loadu_pd(slot_ri + s) + _mm256_loadu_pd(slot_rj + s);
                    const detail::P4 bound = rsum * rsum * stays_below;
                    if (_mm256_movemask_pd(_mm256_cmp_pd(dist2, bound, _CMP_LT_OQ)) != 15) {
                        for (std::size_t l = 0; l < 4; ++l) visit(k + l);
                        continue;
                    }
                    _mm256_storeu_pd(a.dx + listed, d.x);
                    _mm256_storeu_pd(a.dy + listed, d.y);
                    _mm256_storeu_pd(a.dz + listed, d.z);
                    _mm256_storeu_pd(a.dist2 + listed, dist2);
                    for (std::size_t l = 0; l < 4; ++l)
                        a.from[listed + l] = static_cast<Index>(s + l);
                    listed += 4;
                }
#endif
                for (; k < was_touching; ++k) visit(k);
                // The pairs apart: a contact forms on overlap (rare; taken in below). One whose
                // deadlines have not passed cannot touch yet (Scene::moved_sum_) and is skipped.
                // Contacts that form, and their places in the list of pairs apart (rare: an
                // empty vector does not allocate).
                std::vector<detail::Entry> formed_here;
                std::vector<Index> formed_places;
                const Index* const apart = C.apart.data() + begin;
                double* const deadline = C.apart_deadline.data() + 2 * begin;
                const std::size_t apart_count = static_cast<std::size_t>(C.apart_count[b]);
                // Deadlines are set for pairs that the last step's pace would take some ten
                // steps to bring into contact; the others are tested again next step.
                const double horizon = 60 * s.last_move_;
                const bool skip = skip_by_deadline; // locals, see above
                const double moved_now = s.moved_sum_, affine_now = affine_sum_exp;
                // The pairs whose deadlines have passed are picked 64 at a time into a mask,
                // without a branch per pair, then visited in order.
                for (std::size_t k0 = 0; k0 < apart_count; k0 += 64) {
                    const std::size_t kn = std::min<std::size_t>(64, apart_count - k0);
                    std::uint64_t due = 0;
                    for (std::size_t l = 0; l < kn; ++l) {
                        const double* const at = deadline + 2 * (k0 + l);
                        due |= static_cast<std::uint64_t>(!skip | !(at[0] > moved_now) |
                                                          !(at[1] > affine_now))
                               << l;
                    }
                    for (; due != 0; due &= due - 1) {
                        const std::size_t k = k0 + static_cast<std::size_t>(__builtin_ctzll(due));
                        const std::size_t c = static_cast<std::size_t>(apart[k]);
                        const Index i = pair_i[c], j = pair_j[c];
                        const double rsum = radius[i] + radius[j];
                        const auto [dx, dy, dz, dist2] =
                            detail::branch(pos[i], pos[j], shift_vec[pair_shift[c]]);
                        if (dist2 >= rsum * rsum) { // NaN goes on
                            if (dist2 > (rsum + horizon) * (rsum + horizon)) {
                                const double dist = std::sqrt(dist2), gap = dist - rsum;
                                deadline[2 * k] = moved_now + gap / 6;
                                deadline[2 * k + 1] = affine_now + gap / (2 * dist);
                            }
                            continue;
                        }
                        const detail::Entry e{
                            dx,        dy,        dz,          dist2,
                            radius[i], radius[j], r_mean_c[c], static_cast<Index>(c),
                            i,         j,         -1};
                        // Rounding may still put it at delta < 0, where it does not form unless
                        // adhesion holds it.
                        const double delta = rsum - std::sqrt(dist2);
                        if (delta < 0 && opens(e, delta)) continue;
                        touching[c] = 1;
                        formed_at[begin + acc.formed++] = static_cast<Index>(c);
                        formed_here.push_back(e);
                        formed_places.push_back(static_cast<Index>(k));
                    }
                }
                // The contacts that opened: the slots that the list skipped (found here, not in
                // the loop, where a vector's growth would make the compiler reload its state).
                std::vector<Index> opened_pairs;
                if (listed < was_touching)
                    for (std::size_t k = 0, q = 0; k < was_touching; ++k) {
                        if (q < listed && a.from[q] == static_cast<Index>(base + k))
                            ++q;
                        else
                            opened_pairs.push_back(C.slot_pair[base + k]);
                    }
                if (!formed_here.empty()) moved = true;
                // The pairs of the contacts kept, from their old slots, for the merge and the
                // move.
                if (moved)
                    for (std::size_t k = 0; k < listed; ++k)
                        a.c[k] = C.slot_pair[static_cast<std::size_t>(a.from[k])];
                if (!formed_here.empty()) listed = a.merge(listed, formed_here);
                a.size = listed;
                C.slot_count[b] = static_cast<Index>(a.size);
                // Unless a contact formed or opened, every contact keeps its slot.
                if (moved) {
                    for (std::size_t k = detail::move_history(hist, base, a); k < a.size; ++k)
                        C.place(base + k, static_cast<std::size_t>(a.c[k]), radius);
                    C.pad_slots(b, radius);
                    C.edit_apart(b, formed_places, opened_pairs);
                }
                for (std::size_t k = a.size; a.size > 0 && k % W != 0; ++k) {
                    a.dx[k] = a.dx[a.size - 1];
                    a.dy[k] = a.dy[a.size - 1];
                    a.dz[k] = a.dz[a.size - 1];
                    a.dist2[k] = a.dist2[a.size - 1];
                }

                // The slots after the last one repeat it up to a whole pack (pad_slots).
                detail::copy_motion(a, (a.size + W - 1) / W * W, base, slot_i, slot_j, vel, angvel);

                // Pass 2: the law on W touching contacts at a time. The stress is summed in eight
                // partial sums (contact k of the block into k mod 8), added in order at the end:
                // the same sums, bit for bit, whatever the pack width, and no lane-by-lane
                // additions in the loop. The largest overlap is exact in any order.
                constexpr int stress_packs = 8 / W;
                Pd stress[stress_packs][3][3] = {};
                Pd max_overlap{};
                for (std::size_t k0 = 0; k0 < a.size; k0 += W) {
                    VSL_MCA_MARK("BEGIN");
                    const int count = static_cast<int>(std::min<std::size_t>(W, a.size - k0));
                    const PV d{detail::load(a.dx + k0), detail::load(a.dy + k0),
                               detail::load(a.dz + k0)};
                    const Pd dist = detail::psqrt(detail::load(a.dist2 + k0));
                    const std::size_t s0 = base + k0; // the pack's first slot
                    const Pd ri = detail::load(slot_ri + s0), rj = detail::load(slot_rj + s0);
                    const PV ft_old = detail::load_rows(hist, s0, 0);
                    PV mr_old{};
                    if constexpr (Rolling) mr_old = detail::load_rows(hist, s0, 3);
                    const Pd r_mean = detail::load(slot_r_mean + s0); // Eq. 6, at the rebuild
                    const auto motion = [&](int v) {
                        return PV{detail::load(a.motion[3 * v] + k0),
                                  detail::load(a.motion[3 * v + 1] + k0),
                                  detail::load(a.motion[3 * v + 2] + k0)};
                    };
                    const PV vi = motion(0), vj = motion(1), wi = motion(2), wj = motion(3);
                    const Pd inv_dist = 1.0 / dist;
                    const PV n{d.x * inv_dist, d.y * inv_dist, d.z * inv_dist};
                    const Pd delta = (ri + rj) - dist;
                    const Pd overlap = delta * (1.0 / r_mean);
                    const Pd r_min = detail::pmin_of(ri, rj);
                    const Pd kn = young * r_mean; // Eq. 9
                    const Pd kt = alpha_t * kn;   // Eq. 9
                    const Pd fn = kn * delta;     // Eq. 1, compressive positive
                    Pd f_adh{};
                    if constexpr (Adhesion) f_adh = sigma_a * r_min * r_min; // Eq. 10

                    // Relative velocity of j's contact point with respect to i's, the affine
                    // part L d included so that pairs across a cell face see the cell's
                    // deformation.
                    const Pd ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
                    const PV ld{L(0, 0) * d.x + L(0, 1) * d.y + L(0, 2) * d.z,
                                L(1, 0) * d.x + L(1, 1) * d.y + L(1, 2) * d.z,
                                L(2, 0) * d.x + L(2, 1) * d.y + L(2, 2) * d.z};
                    const PV vrel = vj - vi + ld - cross(ai * wi + aj * wj, n);
                    const PV vt = vrel - dot(vrel, n) * n;
                    const Pd twist = 0.5 * dot(wi + wj, n) * dt;

                    // Eq. 2: incremental tangential spring in the rotated frame.
                    PV ft = detail::rotate_history(ft_old, n, twist) + (kt * dt) * vt;
                    // Eq. 3 with mu constant or from Eq. 4; Eq. 12 adds the adhesive shear
                    // strength.
                    Pd mu;
                    if constexpr (Eq4)
                        mu = detail::friction_eq4(stress_per_overlap * detail::pabs(overlap),
                                                  mu_min, mu_max);
                    else
                        mu = detail::splat(mu_const);
                    const Pd trial = mu * fn + f_adh;
                    const Pd limit = detail::pmax0(trial);
                    const Pd ft2 = dot(ft, ft);
                    const Pm slide = ft2 > limit * limit;
                    if (detail::any(slide)) {
                        const Pd scale = limit / detail::psqrt(ft2);
                        // Energy lost to sliding: stored before plus the work of the rotated
                        // force over the increment, minus stored after, i.e. (|trial|^2 -
                        // limit^2)/2kt - kt|du|^2/2. Exact for steady sliding and for a limit
                        // that drops (Eq. 4, a change of mu).
                        if constexpr (Energy) {
                            const Pd e =
                                0.5 * (ft2 - limit * limit) / kt - 0.5 * kt * dt * dt * dot(vt, vt);
                            for (int l = 0; l < count; ++l)
                                if (slide[l]) acc.sliding += e[l];
                        }
                        ft = {detail::select(slide, scale * ft.x, ft.x),
                              detail::select(slide, scale * ft.y, ft.y),
                              detail::select(slide, scale * ft.z, ft.z)};
                    }

                    const PV f = (-fn) * n + ft; // on i
                    const PV nxft = cross(n, ft);
                    PV ti = ai * nxft, tj = aj * nxft;
                    PV mr{};
                    if constexpr (Rolling) {
                        // Eq. 7: rolling moment from the relative rotation, twist excluded (the
                        // model has no twisting resistance); Eq. 8: plastic cap.
                        const Pd kr = alpha_r * ri * rj * kt; // Eq. 9
                        PV dtheta = detail::splat(dt) * (wj - wi);
                        dtheta = dtheta - dot(dtheta, n) * n;
                        mr = detail::rotate_history(mr_old, n, twist) + kr * dtheta;
                        const Pd m_limit = detail::pabs(fn) * eta_r * r_min;
                        const Pd m2 = dot(mr, mr);
                        const Pm cap = m2 > m_limit * m_limit;
                        if (detail::any(cap)) {
                            const Pd scale = m_limit / detail::psqrt(m2);
                            if constexpr (Energy) {
                                const Pd e = 0.5 * (m2 - m_limit * m_limit) / kr -
                                             0.5 * kr * dot(dtheta, dtheta);
                                for (int l = 0; l < count; ++l)
                                    if (cap[l]) acc.rolling += e[l];
                            }
                            mr = {detail::select(cap, scale * mr.x, mr.x),
                                  detail::select(cap, scale * mr.y, mr.y),
                                  detail::select(cap, scale * mr.z, mr.z)};
                        }
                        ti = ti + mr;
                        tj = tj - mr;
                    }

                    // Force on j (x) branch: Love-Weber, contact k of the block into the
                    // partial sum k mod 8. The padding lanes add zero.
                    const Pd fa[3] = {f.x, f.y, f.z}, da[3] = {d.x, d.y, d.z};
                    const Pm real = detail::lane_index() < (Pm{} + count);
                    auto& st = stress[(k0 / W) % stress_packs];
                    for (int r = 0; r < 3; ++r)
                        for (int q = 0; q < 3; ++q)
                            st[r][q] -= detail::select(real, fa[r] * da[q], Pd{});
                    max_overlap = detail::pmax_of(max_overlap, overlap);
                    detail::store_rows(hist, s0, 0, ft);
                    if constexpr (Rolling) detail::store_rows(hist, s0, 3, mr);
                    detail::store_outputs(out, s0, out_force, f);
                    detail::store_outputs(out, s0, out_torque_i, ti);
                    detail::store_outputs(out, s0, out_torque_j, tj);
                    VSL_MCA_MARK("END");
                }
                for (int l = 0; l < W; ++l)
                    acc.max_overlap = std::max(acc.max_overlap, max_overlap[l]);
                for (int r = 0; r < 3; ++r)
                    for (int q = 0; q < 3; ++q) {
                        double sum = 0;
                        for (int l = 0; l < 8; ++l) sum += stress[l / W][r][q][l % W];
                        acc.stress(r, q) = sum;
                    }
                blocks[b] = acc;
            },
            &cost, &s.contact_balance_);

        StepSums sums;
        for (const auto& b : blocks) {
            for (std::size_t k = 0; k < b.formed; ++k) C.add_touching(formed[b.begin + k]);
            sums.stress_sum += b.stress;
            sums.max_overlap_ratio = std::max(sums.max_overlap_ratio, b.max_overlap);
            s.energy.sliding += b.sliding;
            s.energy.rolling += b.rolling;
            s.energy.broken += b.broken;
        }
        s.sums_ = sums;
    }
};

namespace VSL_KERNEL_NS {

/// sign(x) as static_cast<double>((x > 0) - (x < 0)), for a double or a pack.
inline double sign_of(double x) {
    return (x > 0 ? 1.0 : 0.0) - (x < 0 ? 1.0 : 0.0);
}
inline Pd sign_of(Pd x) {
    return select(x > 0, splat(1.0), Pd{}) - select(x < 0, splat(1.0), Pd{});
}

/// `lanes` records of three doubles (x y z, as a Vec3 array) from three consecutive packs:
/// component `Comp` of record l is element 3 l + Comp of the packs a, b, c taken end to end.
template <int Comp>
inline Pd unzip(Pd a, Pd b, Pd c) {
    Pm from_ab{}, from_c{};
    for (int l = 0; l < lanes; ++l) {
        const int e = 3 * l + Comp;
        from_ab[l] = e < 2 * lanes ? e : 0;
        from_c[l] = e < 2 * lanes ? l : lanes + (e - 2 * lanes);
    }
    return __builtin_shuffle(__builtin_shuffle(a, b, from_ab), c, from_c);
}
/// Pack k (0, 1, 2) of the records whose components are x, y, z, the inverse of unzip.
template <int K>
inline Pd zip(const PV& v) {
    Pm from_xy{}, from_z{};
    for (int e = 0; e < lanes; ++e) {
        const int g = K * lanes + e, l = g / 3, comp = g % 3;
        from_xy[e] = comp == 0 ? l : (comp == 1 ? lanes + l : 0);
        from_z[e] = comp == 2 ? lanes + l : e;
    }
    return __builtin_shuffle(__builtin_shuffle(v.x, v.y, from_xy), v.z, from_z);
}
inline PV load_records(const double* p) {
    const Pd a = load(p), b = load(p + lanes), c = load(p + 2 * lanes);
    return {unzip<0>(a, b, c), unzip<1>(a, b, c), unzip<2>(a, b, c)};
}
inline void store_records(double* p, const PV& v) {
    store(p, zip<0>(v));
    store(p + lanes, zip<1>(v));
    store(p + 2 * lanes, zip<2>(v));
}
inline V3<double> load_records_1(const double* p) {
    return {p[0], p[1], p[2]};
}
inline void store_records_1(double* p, const V3<double>& v) {
    p[0] = v.x;
    p[1] = v.y;
    p[2] = v.z;
}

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
/// packs of x, y and z and back by shuffles. With energy tracking the block sums are added in
/// particle order, so that case runs one particle at a time.
template <>
struct MotionKernel<VSL_KERNEL_LANES> {
    template <bool Energy>
    static ParticleBlockSums update(const MotionStep& u, std::size_t begin, std::size_t end) {
        namespace detail = VSL_KERNEL_NS;
        constexpr int W = detail::lanes;
        ParticleBlockSums acc;
        std::size_t p = begin;
        if constexpr (!Energy) {
            for (; p + W <= end; p += W) {
                const std::size_t q = 3 * p;
                detail::PV x = detail::load_records(u.pos + q), v = detail::load_records(u.vel + q),
                           w = detail::load_records(u.angvel + q),
                           drift = detail::load_records(u.drift + q);
                const detail::PV f = detail::load_records(u.force + q),
                                 t = detail::load_records(u.torque + q);
                const auto sums =
                    detail::move<false>(u, x, v, w, drift, f, t, detail::load(u.inv_mass + p),
                                        detail::load(u.inv_inertia + p));
                detail::store_records(u.pos + q, x);
                detail::store_records(u.vel + q, v);
                detail::store_records(u.angvel + q, w);
                detail::store_records(u.drift + q, drift);
                for (int l = 0; l < W; ++l) {
                    acc.max_drift2 = std::max(acc.max_drift2, sums.drift2[l]);
                    acc.max_move2 = std::max(acc.max_move2, sums.move2[l]);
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
