// Pass 1 of the contact kernel for one block of pairs: the contact test, the contacts that open
// or form, and the list of the touching ones (ActiveList) for pass 2. Included by kernel/body.hpp
// once per instruction set, inside VSL_KERNEL_NS: no include guard on purpose.
//
// The functions here are forced inline into the kernel's block function: the block's arrays
// and constants are locals there, where a byte or a double stored in a loop cannot alias them;
// through a call's arguments in memory the compiler would reload them for each pair.

namespace vsl {

namespace VSL_KERNEL_NS {

/// Whether a pair at or beyond contact (delta < 0) opens (Eq. 11): then it is taken out, with
/// the elastic energy it stored counted as lost. A contact forms on overlap only; an adhesive
/// one may then stretch.
template <bool Energy, class Law>
struct Opening {
    const Law& law;
    const double* hist;
    ContactList& contacts;
    double& broken;

    [[gnu::always_inline]] bool operator()(const Entry& e, double delta) const {
        const double kn = law.normal.stiffness(e.r_mean); // Eq. 9
        const double fn = kn * delta;                     // Eq. 1
        const double r_min = std::min(e.ri, e.rj);
        const bool lost = !contacts.bond_lost.empty() && contacts.bond_lost[e.c];
        if (law.adhesive.holds(fn, r_min, lost)) return false; // Eqs. 10-11
        if constexpr (Energy) {
            const double kt = law.normal.tangential(kn);
            double en = 0.5 * fn * fn / kn + 0.5 * history_vec(hist, e.from, 0).squaredNorm() / kt;
            if constexpr (Law::rolling_on)
                en += 0.5 * history_vec(hist, e.from, 3).squaredNorm() /
                      law.rolling.stiffness(e.ri, e.rj, kt);
            broken += en;
        }
        contacts.leave(static_cast<std::size_t>(e.c));
        return true;
    }
};

/// The touching contacts of the block (slots [base, base + was_touching), pair order), tested
/// from their slots; those that stay go to the front of `a` with their branch vector. Returns
/// how many stay.
///
/// One that stays below the bound keeps delta > 0: sqrt(dist2), rounded, is below rsum (the
/// margin is millions of times the rounding of either side), so its distance waits for pass 2,
/// a pack at a time; one above it may open.
template <class Open>
[[gnu::always_inline]] inline std::size_t
list_touching(const Open& opens, const ContactList& C, const Vec3* pos, const Vec3* shift_vec,
              std::size_t base, std::size_t was_touching, ActiveList& a) {
    constexpr double stays_below = 1 - 1e-9; // of rsum^2: the bound on dist2
    std::size_t listed = 0;                  // a local: as a member of `a` it went through memory
    const Index* const slot_i = C.slot_i.data();
    const Index* const slot_j = C.slot_j.data();
    const std::uint8_t* const slot_shift = C.slot_shift.data();
    const double* const slot_ri = C.slot_ri.data();
    const double* const slot_rj = C.slot_rj.data();
    const double* const slot_r_mean = C.slot_r_mean.data();
    const auto visit = [&](std::size_t k) {
        const std::size_t s = base + k;
        const auto [dx, dy, dz, dist2] =
            branch(pos[slot_i[s]], pos[slot_j[s]], shift_vec[slot_shift[s]]);
        const double rsum = slot_ri[s] + slot_rj[s];
        if (!(dist2 < rsum * rsum * stays_below)) {
            const double delta = rsum - std::sqrt(dist2);
            if (delta < 0) {
                const Entry e{dx,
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
                if (opens(e, delta)) return;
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
    // Four at a time, by the same operations as branch() lane by lane; four that all stay below
    // the bound (nearly always) go to the list at once, the others one by one.
    for (; k + 4 <= was_touching; k += 4) {
        const std::size_t s = base + k;
        // As branch(): (pj - pi) + shift, and x, y, z summed left to right.
        const V3<P4> d = (load_xyz4(pos, slot_j + s) - load_xyz4(pos, slot_i + s)) +
                         load_xyz4(shift_vec, slot_shift + s);
        const P4 dist2 = dot(d, d);
        const P4 rsum = _mm256_loadu_pd(slot_ri + s) + _mm256_loadu_pd(slot_rj + s);
        const P4 bound = rsum * rsum * stays_below;
        if (_mm256_movemask_pd(_mm256_cmp_pd(dist2, bound, _CMP_LT_OQ)) != 15) {
            for (std::size_t l = 0; l < 4; ++l) visit(k + l);
            continue;
        }
        _mm256_storeu_pd(a.dx + listed, d.x);
        _mm256_storeu_pd(a.dy + listed, d.y);
        _mm256_storeu_pd(a.dz + listed, d.z);
        _mm256_storeu_pd(a.dist2 + listed, dist2);
        for (std::size_t l = 0; l < 4; ++l) a.from[listed + l] = static_cast<Index>(s + l);
        listed += 4;
    }
#endif
    for (; k < was_touching; ++k) visit(k);
    return listed;
}

/// The contacts that formed in one block (rare: empty vectors do not allocate): their entries,
/// in pair order, and their places in the block's list of pairs apart.
struct Formed {
    std::vector<Entry> entries;
    std::vector<Index> places;
};

/// The block's pairs apart (b, from pair `begin`): a contact forms on overlap (rare). One whose
/// deadlines have not passed cannot touch yet (Scene::moved_sum_) and is skipped. A contact
/// that forms is flagged, listed in u.formed from `begin` (`count` of them so far) and in
/// `formed`.
template <class Open>
[[gnu::always_inline]] inline void test_apart(const Open& opens, const ContactStep& u,
                                              std::size_t b, std::size_t begin, std::size_t& count,
                                              Formed& formed) {
    ContactList& C = *u.contacts;
    const Index* const pair_i = C.i.data();
    const Index* const pair_j = C.j.data();
    const std::uint8_t* const pair_shift = C.shift.data();
    std::uint8_t* const touching = C.touching.data();
    const double* const r_mean_c = C.r_mean.data();
    const Vec3* const shift_vec = u.shifts;
    const Vec3* const pos = u.pos;
    const double* const radius = u.radius;
    Index* const formed_at = u.formed;
    const Index* const apart = C.apart.data() + begin;
    double* const deadline = C.apart_deadline.data() + 2 * begin;
    const std::size_t apart_count = static_cast<std::size_t>(C.apart_count[b]);
    // Deadlines are set for pairs that the last step's pace would take some ten steps to bring
    // into contact; the others are tested again next step.
    const double horizon = 60 * u.last_move;
    const bool skip = u.skip_by_deadline; // locals, see above
    const double moved_now = u.moved_sum, affine_now = u.affine_sum_exp;
    // The pairs whose deadlines have passed are picked 64 at a time into a mask, without a
    // branch per pair, then visited in order.
    for (std::size_t k0 = 0; k0 < apart_count; k0 += 64) {
        const std::size_t kn = std::min<std::size_t>(64, apart_count - k0);
        std::uint64_t due = 0;
        for (std::size_t l = 0; l < kn; ++l) {
            const double* const at = deadline + 2 * (k0 + l);
            due |= static_cast<std::uint64_t>(!skip | !(at[0] > moved_now) | !(at[1] > affine_now))
                   << l;
        }
        for (; due != 0; due &= due - 1) {
            const std::size_t k = k0 + static_cast<std::size_t>(__builtin_ctzll(due));
            const std::size_t c = static_cast<std::size_t>(apart[k]);
            const Index i = pair_i[c], j = pair_j[c];
            const double rsum = radius[i] + radius[j];
            const auto [dx, dy, dz, dist2] = branch(pos[i], pos[j], shift_vec[pair_shift[c]]);
            if (dist2 >= rsum * rsum) { // NaN goes on
                if (dist2 > (rsum + horizon) * (rsum + horizon)) {
                    const double dist = std::sqrt(dist2), gap = dist - rsum;
                    deadline[2 * k] = moved_now + gap / 6;
                    deadline[2 * k + 1] = affine_now + gap / (2 * dist);
                }
                continue;
            }
            const Entry e{dx,        dy,        dz,          dist2,
                          radius[i], radius[j], r_mean_c[c], static_cast<Index>(c),
                          i,         j,         -1};
            // Rounding may still put it at delta < 0, where it does not form unless adhesion
            // holds it.
            const double delta = rsum - std::sqrt(dist2);
            if (delta < 0 && opens(e, delta)) continue;
            touching[c] = 1;
            formed_at[begin + count++] = static_cast<Index>(c);
            formed.entries.push_back(e);
            formed.places.push_back(static_cast<Index>(k));
        }
    }
}

/// After the tests: the list of block b takes in the contacts that formed, and, if any formed
/// or opened, its slots move (history, constants, the list of pairs apart). The list is then
/// padded to a whole pack by repeating its last entry.
[[gnu::always_inline]] inline void settle_block(ContactList& C, const double* radius, std::size_t b,
                                                std::size_t listed, std::size_t was_touching,
                                                const Formed& formed, ActiveList& a) {
    constexpr int W = lanes;
    const std::size_t base = b * slot_stride;
    // The contacts that opened: the slots that the list skipped (found here, not in the loop,
    // where a vector's growth would make the compiler reload its state).
    std::vector<Index> opened_pairs;
    if (listed < was_touching)
        for (std::size_t k = 0, q = 0; k < was_touching; ++k) {
            if (q < listed && a.from[q] == static_cast<Index>(base + k))
                ++q;
            else
                opened_pairs.push_back(C.slot_pair[base + k]);
        }
    const bool moved = listed < was_touching || !formed.entries.empty(); // the slots move
    // The pairs of the contacts kept, from their old slots, for the merge and the move.
    if (moved)
        for (std::size_t k = 0; k < listed; ++k)
            a.c[k] = C.slot_pair[static_cast<std::size_t>(a.from[k])];
    if (!formed.entries.empty()) listed = a.merge(listed, formed.entries);
    a.size = listed;
    C.slot_count[b] = static_cast<Index>(a.size);
    // Unless a contact formed or opened, every contact keeps its slot.
    if (moved) {
        for (std::size_t k = move_history(C.history.data(), base, a); k < a.size; ++k)
            C.place(base + k, static_cast<std::size_t>(a.c[k]), radius);
        C.pad_slots(b, radius);
        C.edit_apart(b, formed.places, opened_pairs);
    }
    for (std::size_t k = a.size; a.size > 0 && k % W != 0; ++k) {
        a.dx[k] = a.dx[a.size - 1];
        a.dy[k] = a.dy[a.size - 1];
        a.dz[k] = a.dz[a.size - 1];
        a.dist2[k] = a.dist2[a.size - 1];
    }
}

/// Pass 1 of block b (its first pair `begin`): fills `a` with the block's touching contacts,
/// in pair order, their slots in place and their velocities copied (copy_motion); adds the
/// energy of the contacts that open and counts those that form in `acc`.
template <bool Energy, class Law>
[[gnu::always_inline]] inline void pair_search(const Law& law, const ContactStep& u, std::size_t b,
                                               std::size_t begin, ActiveList& a,
                                               ContactBlockSums& acc) {
    constexpr int W = lanes;
    ContactList& C = *u.contacts;
    const std::size_t base = b * slot_stride;
    const Opening<Energy, Law> opens{law, C.history.data(), C, acc.broken};
    const std::size_t was_touching = static_cast<std::size_t>(C.slot_count[b]);
    const std::size_t listed = list_touching(opens, C, u.pos, u.shifts, base, was_touching, a);
    Formed formed;
    test_apart(opens, u, b, begin, acc.formed, formed);
    settle_block(C, u.radius, b, listed, was_touching, formed, a);
    // The slots after the last one repeat it up to a whole pack (pad_slots).
    copy_motion(a, (a.size + W - 1) / W * W, base, C.slot_i.data(), C.slot_j.data(), u.vel,
                u.angvel);
}

} // namespace VSL_KERNEL_NS

} // namespace vsl
