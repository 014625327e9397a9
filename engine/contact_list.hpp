#pragma once
// Neighbour pairs (within the Verlet cutoff) and their contact history, in the manner of LAMMPS'
// shear history. Pairs are sorted by (i, j), i < j, so the history can be carried over a rebuild
// by a merge and the per-particle gather runs in a fixed order whatever the thread count.
//
// The touching contacts live in slots: the kernel's block b of pairs (parallel.hpp) keeps its
// touching pairs, in pair order, in slots [b * slot_stride, b * slot_stride + slot_count[b]).
// The history and this step's outputs are stored by slot, eight slots at a time with one row per
// component (history: ft x y z, mr x y z; outputs: force x y z, torque_i x y z, torque_j x y z),
// so the kernel loads and stores them a pack at a time instead of contact by contact. A slot
// keeps its place from step to step while no contact of its block forms or opens; when one does,
// the kernel moves its block's slots (rare). A pair that does not touch has slot_of = zero_slot,
// whose outputs are always zero, so the gather needs no test.
#include "engine/parallel.hpp"
#include "engine/types.hpp"

#include <algorithm>
#include <vector>

namespace vsl {

/// Slots per block: a block's pairs, padded to a whole number of the widest pack (8 doubles).
constexpr std::size_t slot_stride = block_size + 8;
constexpr int history_rows = 6, output_rows = 9;
/// Index of row `row` of slot s in the history or output rows (8 slots per group of rows).
constexpr std::size_t history_at(std::size_t s, int row) {
    return (s >> 3) * (8 * history_rows) + 8 * static_cast<std::size_t>(row) + (s & 7);
}
constexpr std::size_t output_at(std::size_t s, int row) {
    return (s >> 3) * (8 * output_rows) + 8 * static_cast<std::size_t>(row) + (s & 7);
}
/// The output rows: the force on i (x y z), then the torques on i and on j.
constexpr int out_force = 0, out_torque_i = 3, out_torque_j = 6;
/// The distance between two rows of one slot's outputs.
constexpr std::size_t output_row_stride = output_at(0, 1) - output_at(0, 0);

struct ContactList {
    std::vector<Index> i, j;
    std::vector<std::uint8_t> shift;    ///< image of j: Cell::shift_index of k in {-1,0,1}^3
    std::vector<std::uint8_t> touching; ///< 1 while the contact exists (overlap, or adhesive)
    /// Per pair, 1 once its adhesive bond is lost (ContactParams::adhesion_lost_at_slip); empty
    /// in a scene without fragile bonds, so that the others neither store nor read it.
    std::vector<std::uint8_t> bond_lost;
    /// Per pair, 1 while its springs are in the step estimate (critical_step.hpp): touching at
    /// the last estimate, or counted by the guard since it formed. A contact that opens and forms
    /// again between estimates (a chattering one) is then counted once, not at each closing.
    std::vector<std::uint8_t> estimated;
    // Per-pair constants, derived from the radii at each rebuild (and on checkpoint load), so
    // the kernel does not divide for them every step.
    std::vector<double> r_mean; ///< R_mean = 2 R_i R_j / (R_i + R_j), Eq. 6
    // Slots (see above). History: ft, the tangential force on i (Eq. 2), and mr, the rolling
    // moment on i (Eq. 7, zero without rolling). Outputs: the total contact force on i (j gets
    // the opposite) and the torques on i and j, read back by the per-particle gather.
    std::vector<double> history, outputs;
    std::vector<Index> slot_of;    ///< per pair: its slot while touching, else zero_slot()
    std::vector<Index> slot_count; ///< per block: touching pairs (its slots in use)
    std::vector<Index> slot_pair;  ///< per slot in use: its pair
    // Per slot, its pair's particles, image and radii, so that the kernel reads them in slot
    // order rather than through the pair. The slots after a block's last one repeat it up to
    // the widest pack, so that a partial pack reads valid particles.
    std::vector<Index> slot_i, slot_j;
    std::vector<std::uint8_t> slot_shift;
    std::vector<double> slot_ri, slot_rj, slot_r_mean;
    // Per block, its pairs that do not touch, in pair order, at [b * block_size, +
    // apart_count[b]): the kernel tests them apart from the touching ones, so that neither
    // loop branches on whether a pair touches. With each, two deadlines (Scene::step): the
    // pair cannot touch while the scene's motion sums stay below them.
    std::vector<Index> apart, apart_count;
    std::vector<double> apart_deadline; ///< 2 per entry: fluctuation sum, affine exp sum
    // CSR adjacency: entries adj[adj_start[p] .. adj_start[p+1]) are 2*c + (p is j of c).
    std::vector<Index> adj_start, adj;
    // A subset of each particle's adjacency that holds every touching pair, in the same order:
    // touching_adj[adj_start[p] .. adj_start[p] + touching_count[p]). The gather sums only
    // these; leaving out zero outputs does not change a bit (a sum that starts at +0 never
    // becomes -0, and x + 0 = x otherwise). Made by the gather when not valid (after a rebuild
    // or a load); a contact that forms is inserted (add_touching), one that opens stays, with
    // zero outputs, until the next rebuild.
    std::vector<Index> touching_adj, touching_count;
    /// Per entry of touching_adj: out_entry(entry), so that the gather reads the outputs
    /// without going through the pair; kept up to date when slots move (place, leave).
    std::vector<Index> touching_out;
    /// Per adjacency entry (2 c + side): its place in touching_adj, -1 while not listed, so that
    /// a slot that moves finds its entries at once (a block's slots after a contact that forms
    /// or opens all move: at 10 000 spheres the search for them was 9 % of a step).
    std::vector<Index> touching_pos;
    bool touching_list_valid = false;

    /// Takes a contact that formed into both particles' lists (at its place in pair order).
    void add_touching(Index c) {
        if (!touching_list_valid) return;
        insert_touching(i[c], 2 * c);
        insert_touching(j[c], 2 * c + 1);
    }

    std::size_t size() const { return i.size(); }

    Index zero_slot() const { return static_cast<Index>(block_count(size()) * slot_stride); }

    /// Fills the slots from per-pair history (pairs in order; an empty mr means zero) and, if
    /// given, per-pair outputs; a pair that does not touch gets zero_slot and is not stored.
    void set_slots(const std::vector<Vec3>& ft, const std::vector<Vec3>& mr,
                   const std::vector<Vec3>* force = nullptr,
                   const std::vector<Vec3>* torque_i = nullptr,
                   const std::vector<Vec3>* torque_j = nullptr) {
        const std::size_t groups = (static_cast<std::size_t>(zero_slot()) + 8) / 8;
        history.assign(groups * 8 * history_rows, 0.0);
        outputs.assign(groups * 8 * output_rows, 0.0);
        slot_of.assign(size(), zero_slot());
        slot_count.assign(block_count(size()), 0);
        slot_pair.assign(static_cast<std::size_t>(zero_slot()), 0);
        apart.resize(size());
        apart_deadline.resize(2 * size());
        apart_count.assign(block_count(size()), 0);
        for (std::size_t b = 0; b < block_count(size()); ++b) list_apart(b);
        for (std::size_t c = 0; c < size(); ++c) {
            if (!touching[c]) continue;
            const std::size_t b = c / block_size;
            const std::size_t s = b * slot_stride + static_cast<std::size_t>(slot_count[b]++);
            slot_of[c] = static_cast<Index>(s);
            slot_pair[s] = static_cast<Index>(c);
            for (int a = 0; a < 3; ++a) {
                history[history_at(s, a)] = ft[c][a];
                if (!mr.empty()) history[history_at(s, 3 + a)] = mr[c][a];
                if (force) {
                    outputs[output_at(s, out_force + a)] = (*force)[c][a];
                    outputs[output_at(s, out_torque_i + a)] = (*torque_i)[c][a];
                    outputs[output_at(s, out_torque_j + a)] = (*torque_j)[c][a];
                }
            }
        }
    }

    /// Lists block b's pairs that do not touch, each to be tested at the next step.
    void list_apart(std::size_t b) {
        const std::size_t begin = b * block_size, end = std::min(size(), begin + block_size);
        std::size_t n = 0;
        for (std::size_t c = begin; c < end; ++c) {
            if (touching[c]) continue;
            apart[begin + n] = static_cast<Index>(c);
            // The sums are never negative: -1 is due at once.
            apart_deadline[2 * (begin + n)] = apart_deadline[2 * (begin + n) + 1] = -1.0;
            ++n;
        }
        apart_count[b] = static_cast<Index>(n);
    }

    /// After contacts of block b formed (these places of its list of pairs apart, in order) and
    /// opened (these pairs, in pair order): the list edited in place. The pairs that stay keep
    /// their deadlines (they bound sums that never decrease, so they hold whatever the slots
    /// do); an opened one is due at once.
    void edit_apart(std::size_t b, const std::vector<Index>& formed_places,
                    const std::vector<Index>& opened) {
        Index* const list = apart.data() + b * block_size;
        double* const deadline = apart_deadline.data() + 2 * b * block_size;
        const auto move = [&](std::size_t to, std::size_t from) {
            list[to] = list[from];
            deadline[2 * to] = deadline[2 * from];
            deadline[2 * to + 1] = deadline[2 * from + 1];
        };
        auto n = static_cast<std::size_t>(apart_count[b]);
        if (!formed_places.empty()) {
            std::size_t out = static_cast<std::size_t>(formed_places[0]), q = 0;
            for (std::size_t k = out; k < n; ++k) {
                if (q < formed_places.size() && static_cast<std::size_t>(formed_places[q]) == k)
                    ++q;
                else
                    move(out++, k);
            }
            n = out;
        }
        // The opened pairs merged in from the back.
        std::size_t out = n + opened.size(), p = n, q = opened.size();
        while (q > 0) {
            if (p > 0 && list[p - 1] > opened[q - 1]) {
                move(--out, --p);
            } else {
                list[--out] = opened[--q];
                deadline[2 * out] = deadline[2 * out + 1] = -1.0;
            }
        }
        apart_count[b] = static_cast<Index>(n + opened.size());
    }

    /// Sets every rolling moment to zero (when rolling resistance is switched on).
    void clear_rolling_history() {
        for (std::size_t g = 0; g < history.size(); g += 8 * history_rows)
            for (std::size_t k = 3 * 8; k < 6 * 8; ++k) history[g + k] = 0.0;
    }

    // Per pair, zero for a pair that does not touch.
    Vec3 ft_of(std::size_t c) const { return history_row(c, 0); }
    Vec3 mr_of(std::size_t c) const { return history_row(c, 3); }
    Vec3 force_of(std::size_t c) const { return output_row(c, out_force); }
    Vec3 torque_i_of(std::size_t c) const { return output_row(c, out_torque_i); }
    Vec3 torque_j_of(std::size_t c) const { return output_row(c, out_torque_j); }
    /// A per-pair copy of one of the above, for checkpoints and hashes.
    template <class Of>
    std::vector<Vec3> per_pair(Of of) const {
        std::vector<Vec3> v(size());
        for (std::size_t c = 0; c < size(); ++c) v[c] = (this->*of)(c);
        return v;
    }

    /// Computes the per-pair constants, and the slots' (after set_slots); radii are those of
    /// the particles (constant in a scene).
    void set_pair_constants(const std::vector<double>& radius) {
        r_mean.resize(size());
        for (std::size_t c = 0; c < size(); ++c) {
            const double ri = radius[i[c]], rj = radius[j[c]];
            r_mean[c] = 2.0 * ri * rj / (ri + rj); // Eq. 6, as the kernel wrote it before
        }
        const auto slots = static_cast<std::size_t>(zero_slot());
        slot_i.assign(slots, 0);
        slot_j.assign(slots, 0);
        slot_shift.assign(slots, 0);
        slot_ri.assign(slots, 0.0);
        slot_rj.assign(slots, 0.0);
        slot_r_mean.assign(slots, 0.0);
        for (std::size_t b = 0; b < block_count(size()); ++b) {
            const std::size_t base = b * slot_stride;
            for (std::size_t k = 0; k < static_cast<std::size_t>(slot_count[b]); ++k)
                set_slot(base + k, static_cast<std::size_t>(slot_pair[base + k]), radius.data());
            pad_slots(b, radius.data());
        }
    }
    /// Slot s now holds pair c (the kernel, after a block's slots moved): the pair's slot, its
    /// entries in the touching lists and the slot's constants follow.
    void place(std::size_t s, std::size_t c, const double* radius) {
        slot_pair[s] = static_cast<Index>(c);
        slot_of[c] = static_cast<Index>(s);
        refresh_touching_out(c);
        set_slot(s, c, radius);
    }
    /// Pair c no longer touches: it keeps its entries in the touching lists until the next
    /// rebuild, with the zero outputs of zero_slot, and a bond again if it forms again.
    void leave(std::size_t c) {
        touching[c] = 0;
        if (!bond_lost.empty()) bond_lost[c] = 0; // a contact that forms again is bonded
        slot_of[c] = zero_slot();
        refresh_touching_out(c);
    }
    /// The constants of slot s for pair c.
    void set_slot(std::size_t s, std::size_t c, const double* radius) {
        slot_i[s] = i[c];
        slot_j[s] = j[c];
        slot_shift[s] = shift[c];
        slot_ri[s] = radius[i[c]];
        slot_rj[s] = radius[j[c]];
        slot_r_mean[s] = r_mean[c];
    }
    /// Repeats block b's last slot's constants in the next slots, up to a whole pack of 8.
    void pad_slots(std::size_t b, const double* radius) {
        const auto count = static_cast<std::size_t>(slot_count[b]);
        if (count == 0) return;
        const std::size_t last = b * slot_stride + count - 1;
        for (std::size_t s = last + 1; (s - b * slot_stride) % 8 != 0; ++s)
            set_slot(s, static_cast<std::size_t>(slot_pair[last]), radius);
    }

    Vec3 history_row(std::size_t c, int row) const {
        if (!touching[c]) return Vec3::Zero();
        const std::size_t s = static_cast<std::size_t>(slot_of[c]);
        return {history[history_at(s, row)], history[history_at(s, row + 1)],
                history[history_at(s, row + 2)]};
    }
    Vec3 output_row(std::size_t c, int row) const {
        const std::size_t s = static_cast<std::size_t>(slot_of[c]);
        return {outputs[output_at(s, row)], outputs[output_at(s, row + 1)],
                outputs[output_at(s, row + 2)]};
    }

    void insert_touching(Index p, Index e) {
        Index* list = touching_adj.data() + adj_start[p];
        Index* outs = touching_out.data() + adj_start[p];
        Index k = touching_count[p];
        const Index listed = touching_pos[static_cast<std::size_t>(e)];
        if (listed >= 0) { // opened earlier and still listed
            touching_out[static_cast<std::size_t>(listed)] = out_entry(e);
            return;
        }
        for (; k > 0 && list[k - 1] > e; --k) {
            list[k] = list[k - 1];
            outs[k] = outs[k - 1];
            touching_pos[static_cast<std::size_t>(list[k])] = adj_start[p] + k;
        }
        list[k] = e;
        outs[k] = out_entry(e);
        touching_pos[static_cast<std::size_t>(e)] = adj_start[p] + k;
        ++touching_count[p];
    }
    /// For adjacency entry e (pair e >> 1, side e & 1): 2 (offset of the pair's first output
    /// row) + side.
    Index out_entry(Index e) const {
        const auto s = static_cast<std::size_t>(slot_of[static_cast<std::size_t>(e >> 1)]);
        return static_cast<Index>(2 * output_at(s, 0)) + (e & 1);
    }

    /// After slot_of[c] changed: its entries in the touching lists of its particles, if listed.
    void refresh_touching_out(std::size_t c) {
        if (!touching_list_valid) return;
        for (Index side = 0; side < 2; ++side) {
            const Index e = static_cast<Index>(2 * c) + side;
            const Index at = touching_pos[static_cast<std::size_t>(e)];
            if (at >= 0) touching_out[static_cast<std::size_t>(at)] = out_entry(e);
        }
    }

    void build_adjacency(std::size_t particles) {
        adj_start.assign(particles + 1, 0);
        for (std::size_t c = 0; c < size(); ++c) {
            ++adj_start[i[c] + 1];
            ++adj_start[j[c] + 1];
        }
        for (std::size_t p = 0; p < particles; ++p) adj_start[p + 1] += adj_start[p];
        adj.resize(2 * size());
        touching_adj.resize(2 * size());
        touching_out.resize(2 * size());
        touching_pos.assign(2 * size(), -1);
        touching_count.assign(particles, 0);
        touching_list_valid = false;
        std::vector<Index> fill(adj_start.begin(), adj_start.end() - 1);
        for (std::size_t c = 0; c < size(); ++c) {
            adj[fill[i[c]]++] = static_cast<Index>(2 * c);
            adj[fill[j[c]]++] = static_cast<Index>(2 * c + 1);
        }
    }
};

} // namespace vsl
