// The contact law of Sibille et al. (2021) and pass 2 of the contact kernel, which runs it on a
// block's touching contacts a pack at a time. Included by kernel/body.hpp once per instruction
// set, inside VSL_KERNEL_NS: no include guard on purpose.
//
// The law is composed at compile time from parts, as MercuryDPM composes its species
// (Species<Normal, Friction, Adhesive>): the normal spring (Eqs. 1, 9), Coulomb friction with a
// constant mu or mu from Eq. 4 (Eqs. 2-4), rolling resistance (Eqs. 7-9) and adhesion (Eqs.
// 10-12). Each part is a small struct with its constants and an inline evaluate; a part that is
// off (NoRolling, NoAdhesion) is empty and gives zero or nothing, so a scene without it runs a
// law without it. The parts are forced inline into pass 2's loop, whose body does, lane by
// lane, exactly the IEEE operations of the scalar law in the same order.

namespace vsl {

namespace VSL_KERNEL_NS {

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

/// Eq. 4 from the ratio sigma_c / sigma_c^R of the contact normal stress (Eqs. 5-6) to its
/// reference, for a double or a pack of them.
template <class T>
inline T friction_eq4(T stress_ratio, double mu_min, double mu_max) {
    return mu_min + (mu_max - mu_min) / (stress_ratio + 1.0);
}

/// One pack of contacts in pass 2: its geometry, relative motion and springs, as the parts
/// read them.
struct LawPack {
    PV d, n;           ///< branch vector i to j and unit normal
    Pd ri, rj, r_min;  ///< radii
    Pd delta, overlap; ///< overlap and overlap / R_mean (Eq. 6)
    Pd kn, kt, fn;     ///< Eqs. 1 and 9, fn compressive positive
    Pd f_adh;          ///< Eq. 10, zero without adhesion
    Pd ai, aj;         ///< lever arms from the centres to the contact point
    PV wi, wj, vt;     ///< spins and the tangential relative velocity
    Pd twist;          ///< half the spin about the normal over the step
};

/// Eqs. 1 and 9: the normal spring kn = Ec R_mean and the tangential one kt = alpha_t kn.
struct LinearNormal {
    double young, alpha_t;
    static LinearNormal from(const ContactParams& p) { return {p.young_c, p.alpha_t}; }
    template <class T>
    [[gnu::always_inline]] T stiffness(T r_mean) const {
        return young * r_mean; // Eq. 9
    }
    template <class T>
    [[gnu::always_inline]] T tangential(T kn) const {
        return alpha_t * kn; // Eq. 9
    }
    [[gnu::always_inline]] void evaluate(LawPack& c, Pd r_mean) const {
        c.kn = stiffness(r_mean);
        c.kt = tangential(c.kn);
        c.fn = c.kn * c.delta; // Eq. 1, compressive positive
    }
};

/// Eq. 3 with a constant friction coefficient.
struct ConstantMu {
    double mu;
    static ConstantMu from(const ContactParams& p) { return {p.constant_friction()}; }
    [[gnu::always_inline]] Pd coefficient(Pd) const { return splat(mu); }
};
/// Eq. 4: mu from the contact normal stress.
struct StressMu {
    double mu_min, mu_max;
    // sigma_c / sigma_c^R = |fn| / (pi R_mean^2 sigma_c^R) (Eqs. 5-6) with fn = Ec R_mean delta
    // (Eqs. 1, 9): the overlap ratio delta / R_mean times this.
    double stress_per_overlap;
    static StressMu from(const ContactParams& p) {
        return {p.mu_min, p.mu_max, p.young_c / (pi * p.sigma_c_ref)};
    }
    [[gnu::always_inline]] Pd coefficient(Pd overlap) const {
        return friction_eq4(stress_per_overlap * pabs(overlap), mu_min, mu_max);
    }
};

/// Eqs. 2-3: the incremental tangential spring, capped by Coulomb's limit with mu from `Mu`;
/// Eq. 12 adds the adhesive shear strength to the limit.
template <class Mu>
struct Coulomb {
    Mu mu;
    double dt;
    static Coulomb from(const ContactParams& p, double dt) { return {Mu::from(p), dt}; }
    /// The new tangential force from the old one; adds the energy lost to sliding in the `real`
    /// lanes to their lanes of `sliding`, and marks the lanes that slid in `slid`.
    template <bool Energy>
    [[gnu::always_inline]] PV evaluate(const LawPack& c, const PV& ft_old, Pm real, Pd& sliding,
                                       Pm& slid) const {
        const Pd kt = c.kt;
        // Eq. 2: incremental tangential spring in the rotated frame.
        PV ft = rotate_history(ft_old, c.n, c.twist) + (kt * dt) * c.vt;
        // Eq. 3 with mu constant or from Eq. 4; Eq. 12 adds the adhesive shear strength.
        const Pd trial = mu.coefficient(c.overlap) * c.fn + c.f_adh;
        const Pd limit = pmax0(trial);
        const Pd ft2 = dot(ft, ft);
        const Pm slide = ft2 > limit * limit;
        slid = slide;
        if (any(slide)) {
            const Pd scale = limit / psqrt(ft2);
            // Energy lost to sliding: stored before plus the work of the rotated force over the
            // increment, minus stored after, i.e. (|trial|^2 - limit^2)/2kt - kt|du|^2/2. Exact
            // for steady sliding and for a limit that drops (Eq. 4, a change of mu).
            if constexpr (Energy) {
                const Pd e =
                    0.5 * (ft2 - limit * limit) / kt - 0.5 * kt * dt * dt * dot(c.vt, c.vt);
                sliding += select(slide & real, e, Pd{});
            }
            ft = {select(slide, scale * ft.x, ft.x), select(slide, scale * ft.y, ft.y),
                  select(slide, scale * ft.z, ft.z)};
        }
        return ft;
    }
};

/// No rolling resistance: no moment, no history.
struct NoRolling {
    static constexpr bool on = false;
    static NoRolling from(const ContactParams&, double) { return {}; }
};
/// Eq. 7: rolling moment from the relative rotation, twist excluded (the model has no twisting
/// resistance); Eq. 8: its plastic cap; Eq. 9: its stiffness.
struct RollingResistance {
    static constexpr bool on = true;
    double alpha_r, eta_r, dt;
    static RollingResistance from(const ContactParams& p, double dt) {
        return {p.alpha_r, p.eta_r, dt};
    }
    template <class T>
    [[gnu::always_inline]] T stiffness(T ri, T rj, T kt) const {
        return alpha_r * ri * rj * kt; // Eq. 9
    }
    /// The new rolling moment on i from the old one; adds the energy lost to rolling
    /// plasticity in the `real` lanes to their lanes of `rolling`.
    template <bool Energy>
    [[gnu::always_inline]] PV evaluate(const LawPack& c, const PV& mr_old, Pm real,
                                       Pd& rolling) const {
        const Pd kr = stiffness(c.ri, c.rj, c.kt);
        PV dtheta = splat(dt) * (c.wj - c.wi);
        dtheta = dtheta - dot(dtheta, c.n) * c.n;
        PV mr = rotate_history(mr_old, c.n, c.twist) + kr * dtheta;
        const Pd m_limit = pabs(c.fn) * eta_r * c.r_min;
        const Pd m2 = dot(mr, mr);
        const Pm cap = m2 > m_limit * m_limit;
        if (any(cap)) {
            const Pd scale = m_limit / psqrt(m2);
            if constexpr (Energy) {
                const Pd e = 0.5 * (m2 - m_limit * m_limit) / kr - 0.5 * kr * dot(dtheta, dtheta);
                rolling += select(cap & real, e, Pd{});
            }
            mr = {select(cap, scale * mr.x, mr.x), select(cap, scale * mr.y, mr.y),
                  select(cap, scale * mr.z, mr.z)};
        }
        return mr;
    }
};

/// No adhesion: no adhesive force, and a contact opens as soon as it stops overlapping.
struct NoAdhesion {
    static constexpr bool fragile = false;
    static NoAdhesion from(const ContactParams&) { return {}; }
    template <class T>
    [[gnu::always_inline]] T force(T) const {
        return T{};
    }
    [[gnu::always_inline]] bool holds(double, double, bool) const { return false; }
    void drop_lost(Pd&, const std::uint8_t*, const Index*, int) const {}
    void break_slid(const Pm&, std::uint8_t*, const Index*, int) const {}
};
/// Eq. 10: the adhesive force sigma_a r_min^2; Eq. 11: a contact beyond contact holds while
/// the normal force stays above -f_adh. With fragile bonds (ContactParams::
/// adhesion_lost_at_slip) a contact that has slid has neither force.
struct Adhesive {
    double sigma_a;
    bool fragile;
    static Adhesive from(const ContactParams& p) {
        return {p.sigma_adhesion, p.adhesion_lost_at_slip};
    }
    template <class T>
    [[gnu::always_inline]] T force(T r_min) const {
        return sigma_a * r_min * r_min; // Eq. 10
    }
    [[gnu::always_inline]] bool holds(double fn, double r_min, bool bond_lost) const {
        return !bond_lost && fn > -force(r_min); // Eq. 11
    }
    /// Fragile bonds, pass 2: the pack's contacts whose bond is lost get no adhesive force (Eq.
    /// 12's limit is mu fn alone); `pair` are the pack's pairs.
    [[gnu::always_inline]] void drop_lost(Pd& f_adh, const std::uint8_t* bond_lost,
                                          const Index* pair, int count) const {
        for (int l = 0; l < count; ++l)
            if (bond_lost[pair[l]]) f_adh[l] = 0.0;
    }
    /// Fragile bonds, pass 2: the contacts that slid at this step lose their bond from the next.
    [[gnu::always_inline]] void break_slid(const Pm& slid, std::uint8_t* bond_lost,
                                           const Index* pair, int count) const {
        for (int l = 0; l < count; ++l)
            if (slid[l]) bond_lost[pair[l]] = 1;
    }
};

/// The law composed of its parts; an empty part takes no room.
template <class Normal, class Friction, class Rolling, class Adhesion>
struct ContactLaw {
    Normal normal;
    Friction friction;
    [[no_unique_address]] Rolling rolling;
    [[no_unique_address]] Adhesion adhesive;
    static constexpr bool rolling_on = Rolling::on;
    static ContactLaw from(const ContactParams& p, double dt) {
        return {Normal::from(p), Friction::from(p, dt), Rolling::from(p, dt), Adhesion::from(p)};
    }
};
/// The law for a scene's features (ContactKernel's template flags).
template <bool Rolling, bool Eq4, bool Adhesion>
using LawOf = ContactLaw<LinearNormal, Coulomb<std::conditional_t<Eq4, StressMu, ConstantMu>>,
                         std::conditional_t<Rolling, RollingResistance, NoRolling>,
                         std::conditional_t<Adhesion, Adhesive, NoAdhesion>>;

/// The per-slot arrays pass 2 reads and writes.
struct LawSlots {
    const double *ri, *rj, *r_mean;
    double *hist, *out;
};

/// Pack k0 of the list (its first slot s0): geometry, springs and relative motion.
template <class Law>
[[gnu::always_inline]] inline LawPack contact_pack(const Law& law, const ActiveList& a,
                                                   const LawSlots& slots, std::size_t k0,
                                                   std::size_t s0, const Mat3& L, double dt) {
    LawPack c;
    c.d = {load(a.dx + k0), load(a.dy + k0), load(a.dz + k0)};
    const PV& d = c.d;
    const Pd dist = psqrt(load(a.dist2 + k0));
    c.ri = load(slots.ri + s0);
    c.rj = load(slots.rj + s0);
    const Pd r_mean = load(slots.r_mean + s0); // Eq. 6, at the rebuild
    const auto motion = [&](int v) {
        return PV{load(a.motion[3 * v] + k0), load(a.motion[3 * v + 1] + k0),
                  load(a.motion[3 * v + 2] + k0)};
    };
    const PV vi = motion(0), vj = motion(1);
    c.wi = motion(2);
    c.wj = motion(3);
    const Pd inv_dist = 1.0 / dist;
    c.n = {d.x * inv_dist, d.y * inv_dist, d.z * inv_dist};
    c.delta = (c.ri + c.rj) - dist;
    c.overlap = c.delta * (1.0 / r_mean);
    c.r_min = pmin_of(c.ri, c.rj);
    law.normal.evaluate(c, r_mean);
    c.f_adh = law.adhesive.force(c.r_min);

    // Relative velocity of j's contact point with respect to i's, the affine part L d included
    // so that pairs across a cell face see the cell's deformation.
    c.ai = c.ri - 0.5 * c.delta;
    c.aj = c.rj - 0.5 * c.delta;
    const PV ld{L(0, 0) * d.x + L(0, 1) * d.y + L(0, 2) * d.z,
                L(1, 0) * d.x + L(1, 1) * d.y + L(1, 2) * d.z,
                L(2, 0) * d.x + L(2, 1) * d.y + L(2, 2) * d.z};
    const PV vrel = vj - vi + ld - cross(c.ai * c.wi + c.aj * c.wj, c.n);
    c.vt = vrel - dot(vrel, c.n) * c.n;
    c.twist = 0.5 * dot(c.wi + c.wj, c.n) * dt;
    return c;
}

/// Pass 2 of block b: the law on its touching contacts (a, from pass 1), W at a time. The
/// stress and the energy lost to sliding and rolling are summed in eight partial sums (contact
/// k of the block into k mod 8), added in order at the end: the same sums, bit for bit,
/// whatever the pack width, and no lane-by-lane additions in the loop (for the energy such a
/// loop, a branch per sliding lane, made the kernel 1.7x slower at mu = 0.5 in shear). The
/// largest overlap is exact in any order.
template <bool Energy, class Law>
[[gnu::always_inline]] inline void law_pass(const Law& law, const ContactStep& u, std::size_t b,
                                            const ActiveList& a, ContactBlockSums& acc) {
    constexpr int W = lanes;
    ContactList& C = *u.contacts;
    // The constants and arrays as locals (see pair_search.hpp).
    const Mat3 L = u.vel_grad;
    const double dt = u.dt;
    const LawSlots slots{C.slot_ri.data(), C.slot_rj.data(), C.slot_r_mean.data(), C.history.data(),
                         C.outputs.data()};
    const std::size_t base = b * slot_stride;
    std::uint8_t* const bond_lost = C.bond_lost.data();
    const Index* const slot_pair = C.slot_pair.data();
    constexpr int stress_packs = 8 / W;
    Pd stress[stress_packs][3][3] = {};
    Pd sliding[stress_packs] = {}, rolling[stress_packs] = {}; // the same partial sums
    Pd max_overlap{};
    for (std::size_t k0 = 0; k0 < a.size; k0 += W) {
        VSL_MCA_MARK("BEGIN");
        const int count = static_cast<int>(std::min<std::size_t>(W, a.size - k0));
        const std::size_t s0 = base + k0; // the pack's first slot
        const PV ft_old = load_rows(slots.hist, s0, 0);
        PV mr_old{};
        if constexpr (Law::rolling_on) mr_old = load_rows(slots.hist, s0, 3);
        LawPack c = contact_pack(law, a, slots, k0, s0, L, dt);
        // Fragile bonds (a run-time switch of adhesive scenes only, which are sample
        // preparation's steps 1-2; NoAdhesion's is false at compile time): pairs by slot, as
        // the pack's slots hold them.
        if (law.adhesive.fragile) law.adhesive.drop_lost(c.f_adh, bond_lost, slot_pair + s0, count);
        const Pm real = lane_index() < (Pm{} + count); // the padding lanes add zero
        const std::size_t part = (k0 / W) % stress_packs;
        Pm slid;
        const PV ft = law.friction.template evaluate<Energy>(c, ft_old, real, sliding[part], slid);
        if (law.adhesive.fragile) law.adhesive.break_slid(slid, bond_lost, slot_pair + s0, count);

        const PV f = (-c.fn) * c.n + ft; // on i
        const PV nxft = cross(c.n, ft);
        PV ti = c.ai * nxft, tj = c.aj * nxft;
        PV mr{};
        if constexpr (Law::rolling_on) {
            mr = law.rolling.template evaluate<Energy>(c, mr_old, real, rolling[part]);
            ti = ti + mr;
            tj = tj - mr;
        }

        // Force on j (x) branch: Love-Weber, contact k of the block into the partial sum
        // k mod 8.
        const Pd fa[3] = {f.x, f.y, f.z}, da[3] = {c.d.x, c.d.y, c.d.z};
        auto& st = stress[part];
        for (int r = 0; r < 3; ++r)
            for (int q = 0; q < 3; ++q) st[r][q] -= select(real, fa[r] * da[q], Pd{});
        max_overlap = pmax_of(max_overlap, c.overlap);
        store_rows(slots.hist, s0, 0, ft);
        if constexpr (Law::rolling_on) store_rows(slots.hist, s0, 3, mr);
        store_outputs(slots.out, s0, out_force, f);
        store_outputs(slots.out, s0, out_torque_i, ti);
        store_outputs(slots.out, s0, out_torque_j, tj);
        VSL_MCA_MARK("END");
    }
    for (int l = 0; l < W; ++l) acc.max_overlap = std::max(acc.max_overlap, max_overlap[l]);
    for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) {
            double sum = 0;
            for (int l = 0; l < 8; ++l) sum += stress[l / W][r][q][l % W];
            acc.stress(r, q) = sum;
        }
    if constexpr (Energy)
        for (int l = 0; l < 8; ++l) {
            acc.sliding += sliding[l / W][l % W];
            acc.rolling += rolling[l / W][l % W];
        }
}

} // namespace VSL_KERNEL_NS

} // namespace vsl
