#pragma once
// Neighbour pairs (within the Verlet cutoff) and their contact history, as arrays parallel to the
// pair list, in the manner of LAMMPS' shear history. Pairs are sorted by (i, j), i < j, so the
// history can be carried over a rebuild by a merge and the per-particle gather runs in a fixed
// order whatever the thread count.
//
// Invariant the kernel relies on: a pair that is not touching has zero force and torques, so a
// step leaves the outputs of pairs that stay apart untouched instead of rewriting zeros.
#include "engine/types.hpp"

#include <vector>

namespace vsl {

struct ContactList {
    std::vector<Index> i, j;
    std::vector<std::uint8_t> shift;    ///< image of j: Cell::shift_index of k in {-1,0,1}^3
    std::vector<std::uint8_t> touching; ///< 1 while the contact exists (overlap, or adhesive)
    std::vector<Vec3> ft;               ///< tangential force on i, history of Eq. 2
    std::vector<Vec3> mr;               ///< rolling moment on i, history of Eq. 7 (if rolling)
    // Per-pair constants, derived from the radii at each rebuild (and on checkpoint load), so
    // the kernel does not divide for them every step.
    std::vector<double> r_mean; ///< R_mean = 2 R_i R_j / (R_i + R_j), Eq. 6
    // This step's outputs, read back by the per-particle gather.
    std::vector<Vec3> force; ///< total contact force on i (j gets the opposite)
    std::vector<Vec3> torque_i, torque_j;
    // CSR adjacency: entries adj[adj_start[p] .. adj_start[p+1]) are 2*c + (p is j of c).
    std::vector<Index> adj_start, adj;
    // A subset of each particle's adjacency that holds every touching pair, in the same order:
    // touching_adj[adj_start[p] .. adj_start[p] + touching_count[p]). The gather sums only
    // these; leaving out zero outputs does not change a bit (a sum that starts at +0 never
    // becomes -0, and x + 0 = x otherwise). Made by the gather when not valid (after a rebuild
    // or a load); a contact that forms is inserted (add_touching), one that opens stays, with
    // zero outputs, until the next rebuild.
    std::vector<Index> touching_adj, touching_count;
    bool touching_list_valid = false;

    /// Takes a contact that formed into both particles' lists (at its place in pair order).
    void add_touching(Index c) {
        if (!touching_list_valid) return;
        insert_touching(i[c], 2 * c);
        insert_touching(j[c], 2 * c + 1);
    }

    std::size_t size() const { return i.size(); }

    void resize_outputs(bool rolling) {
        const std::size_t n = size();
        force.assign(n, Vec3::Zero());
        torque_i.assign(n, Vec3::Zero());
        torque_j.assign(n, Vec3::Zero());
        if (rolling && mr.size() != n) mr.resize(n, Vec3::Zero());
    }

    /// Computes the per-pair constants; radii are those of the particles (constant in a scene).
    void set_pair_constants(const std::vector<double>& radius) {
        r_mean.resize(size());
        for (std::size_t c = 0; c < size(); ++c) {
            const double ri = radius[i[c]], rj = radius[j[c]];
            r_mean[c] = 2.0 * ri * rj / (ri + rj); // Eq. 6, as the kernel wrote it before
        }
    }

    void insert_touching(Index p, Index e) {
        Index* list = touching_adj.data() + adj_start[p];
        Index k = touching_count[p];
        for (Index q = 0; q < k; ++q)
            if (list[q] == e) return; // opened earlier and still listed
        for (; k > 0 && list[k - 1] > e; --k) list[k] = list[k - 1];
        list[k] = e;
        ++touching_count[p];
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
