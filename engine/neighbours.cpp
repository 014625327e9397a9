// Neighbour search: a cell list in reduced coordinates with a Verlet skin (after LAMMPS'
// npair_bin), rebuilt only when some pair may have closed the skin, with the contact history
// carried over by a merge of the sorted old and new pair lists.
#include "engine/scene.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsl {

namespace {

struct Candidate {
    std::uint64_t key; // (i << 32) | j
    std::uint8_t shift;
};

std::uint64_t pair_key(Index i, Index j) {
    return (static_cast<std::uint64_t>(i) << 32) | static_cast<std::uint32_t>(j);
}

/// The pairs within reach (r_i + r_j + skin), i < j, sorted by key: reduced coordinates s binned
/// in bins at least one cutoff wide, each particle against the 27 bins around its own.
std::vector<Candidate> find_candidates(const Mat3& h, const std::vector<Vec3>& s,
                                       const std::vector<double>& radius, double skin,
                                       const Vec3& widths, double cutoff) {
    const std::size_t n = s.size();
    int nb[3];
    // Bins at least one cutoff wide. With fewer than three bins along an axis the stencil's
    // offsets -1 and +1 reach the same bin through different images, which stays correct since a
    // cell wider than two cutoffs has at most one image of a pair within reach.
    for (int a = 0; a < 3; ++a) nb[a] = std::max(1, static_cast<int>(widths[a] / cutoff));
    const int nbins = nb[0] * nb[1] * nb[2];
    auto bin_of = [&](const Vec3& r, int a) { return std::min(nb[a] - 1, int(r[a] * nb[a])); };
    std::vector<Index> bin_start(nbins + 1, 0), bin_items(n), bin_id(n);
    for (std::size_t p = 0; p < n; ++p) {
        bin_id[p] = (bin_of(s[p], 0) * nb[1] + bin_of(s[p], 1)) * nb[2] + bin_of(s[p], 2);
        ++bin_start[bin_id[p] + 1];
    }
    for (int b = 0; b < nbins; ++b) bin_start[b + 1] += bin_start[b];
    {
        std::vector<Index> fill(bin_start.begin(), bin_start.end() - 1);
        for (std::size_t p = 0; p < n; ++p) bin_items[fill[bin_id[p]]++] = static_cast<Index>(p);
    }

    // Each unordered pair is seen from both sides of the full 27-bin stencil; keep i < j.
    std::vector<Candidate> cand;
    cand.reserve(8 * n);
    for (std::size_t ip = 0; ip < n; ++ip) {
        const Index i = static_cast<Index>(ip);
        const int b0 = bin_id[i] / (nb[1] * nb[2]), b1 = (bin_id[i] / nb[2]) % nb[1],
                  b2 = bin_id[i] % nb[2];
        for (int o0 = -1; o0 <= 1; ++o0)
            for (int o1 = -1; o1 <= 1; ++o1)
                for (int o2 = -1; o2 <= 1; ++o2) {
                    const int c0 = b0 + o0, c1 = b1 + o1, c2 = b2 + o2;
                    const int k0 = c0 < 0 ? -1 : (c0 >= nb[0] ? 1 : 0);
                    const int k1 = c1 < 0 ? -1 : (c1 >= nb[1] ? 1 : 0);
                    const int k2 = c2 < 0 ? -1 : (c2 >= nb[2] ? 1 : 0);
                    const int bin =
                        ((c0 - k0 * nb[0]) * nb[1] + (c1 - k1 * nb[1])) * nb[2] + (c2 - k2 * nb[2]);
                    const Vec3 k(k0, k1, k2);
                    for (Index q = bin_start[bin]; q < bin_start[bin + 1]; ++q) {
                        const Index j = bin_items[q];
                        if (j <= i) continue;
                        const Vec3 d = h * (s[j] + k - s[i]);
                        const double reach = radius[i] + radius[j] + skin;
                        if (d.squaredNorm() < reach * reach)
                            cand.push_back({pair_key(i, j), static_cast<std::uint8_t>(
                                                                Cell::shift_index(k0, k1, k2))});
                    }
                }
    }
    std::sort(cand.begin(), cand.end(),
              [](const Candidate& a, const Candidate& b) { return a.key < b.key; });

    return cand;
}

} // namespace

void Scene::update_neighbours(bool force) {
    const Mat3 h = cell.h;
    if (!force) {
        // A pair distance changes by at most 2 max|drift| from fluctuations plus
        // |(H H_build^-1 - I) d| <= ||.||_F (2 r_max + skin) from the cell's deformation.
        const double affine = (h * h_at_build_.inverse() - Mat3::Identity()).norm();
        if (2 * max_drift_ + affine * (2 * r_max_ + skin_) <= skin_) return;
    }
    Particles& P = particles;
    const std::size_t n = P.size();
    const Mat3 h_inv = h.inverse();
    const double cutoff = 2 * r_max_ + skin_;
    const Vec3 widths = cell.face_widths();
    for (int a = 0; a < 3; ++a)
        if (widths[a] <= 2 * cutoff)
            throw std::invalid_argument(
                "cell too small: its width across faces (" + std::to_string(widths[a]) +
                " m) must exceed 2 x (2 r_max + skin) = " + std::to_string(2 * cutoff) +
                " m; use more spheres or a larger cell");

    // Wrap positions into the cell and keep their reduced coordinates.
    std::vector<Vec3> s(n);
    for (std::size_t p = 0; p < n; ++p) {
        Vec3 r = h_inv * P.pos[p];
        for (int a = 0; a < 3; ++a) r[a] -= std::floor(r[a]);
        for (int a = 0; a < 3; ++a)
            if (r[a] >= 1.0) r[a] = 0.0;
        s[p] = r;
        P.pos[p] = h * r;
    }

    const std::vector<Candidate> cand = find_candidates(h, s, P.radius, skin_, widths, cutoff);

    // Carry the history of pairs present before and after (both lists sorted by key).
    const bool rolling = contact_.rolling();
    ContactList next;
    const std::size_t m = cand.size();
    next.i.resize(m);
    next.j.resize(m);
    next.shift.resize(m);
    next.touching.assign(m, 0);
    next.estimated.assign(m, 0);
    std::vector<Vec3> ft(m, Vec3::Zero()), mr;
    if (rolling) mr.assign(m, Vec3::Zero());
    const bool bonds = contact_.fragile_bonds(); // then prev's are sized (size_bond_states)
    if (bonds) next.bond_lost.assign(m, 0);
    std::size_t old = 0;
    const ContactList& prev = contacts;
    for (std::size_t c = 0; c < m; ++c) {
        next.i[c] = static_cast<Index>(cand[c].key >> 32);
        next.j[c] = static_cast<Index>(cand[c].key & 0xffffffffu);
        next.shift[c] = cand[c].shift;
        while (old < prev.size() && pair_key(prev.i[old], prev.j[old]) < cand[c].key) ++old;
        const bool kept = old < prev.size() && pair_key(prev.i[old], prev.j[old]) == cand[c].key;
        if (kept) next.estimated[c] = prev.estimated[old]; // sized with the pairs, as touching
        if (kept && prev.touching[old]) {
            next.touching[c] = 1;
            ft[c] = prev.ft_of(old);
            if (rolling) mr[c] = prev.mr_of(old);
            if (bonds) next.bond_lost[c] = prev.bond_lost[old];
        }
    }
    // A touching pair that left the list has opened (its distance exceeds the cutoff) unless it
    // is adhesive and stretched beyond the skin, which Eq. 11 forbids for realistic sigma_A.
    next.set_slots(ft, mr);
    contacts = std::move(next);
    contacts.build_adjacency(n);
    contacts.set_pair_constants(P.radius);
    for (auto& d : P.drift) d.setZero();
    max_drift_ = 0;
    h_at_build_ = h;
    ++rebuild_count;
    refresh_time_step_at_rebuild();
}

} // namespace vsl
