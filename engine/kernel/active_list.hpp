// The touching contacts of one block as pass 1 lists them for pass 2 (ActiveList), and the
// moves of the block's slots when contacts form or open (contact_list.hpp). Included by
// kernel/body.hpp once per instruction set, inside VSL_KERNEL_NS: no include guard on purpose.

namespace vsl {

namespace VSL_KERNEL_NS {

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

} // namespace vsl
