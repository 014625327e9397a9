#pragma once
// Neighbour pairs (within the Verlet cutoff) and their contact history, as arrays parallel to the
// pair list, in the manner of LAMMPS' shear history. Pairs are sorted by (i, j), i < j, so the
// history can be carried over a rebuild by a merge and the per-particle gather runs in a fixed
// order whatever the thread count.
#include "engine/types.hpp"

#include <vector>

namespace vsl {

struct ContactList {
    std::vector<Index> i, j;
    std::vector<std::uint8_t> shift;    ///< image of j: Cell::shift_index of k in {-1,0,1}^3
    std::vector<std::uint8_t> touching; ///< 1 while the contact exists (overlap, or adhesive)
    std::vector<Vec3> ft;               ///< tangential force on i, history of Eq. 2
    std::vector<Vec3> mr;               ///< rolling moment on i, history of Eq. 7 (if rolling)
    // This step's outputs, read back by the per-particle gather.
    std::vector<Vec3> force; ///< total contact force on i (j gets the opposite)
    std::vector<Vec3> torque_i, torque_j;
    // CSR adjacency: entries adj[adj_start[p] .. adj_start[p+1]) are 2*c + (p is j of c).
    std::vector<Index> adj_start, adj;

    std::size_t size() const { return i.size(); }

    void resize_outputs(bool rolling) {
        const std::size_t n = size();
        force.assign(n, Vec3::Zero());
        torque_i.assign(n, Vec3::Zero());
        torque_j.assign(n, Vec3::Zero());
        if (rolling && mr.size() != n) mr.resize(n, Vec3::Zero());
    }

    void build_adjacency(std::size_t particles) {
        adj_start.assign(particles + 1, 0);
        for (std::size_t c = 0; c < size(); ++c) {
            ++adj_start[i[c] + 1];
            ++adj_start[j[c] + 1];
        }
        for (std::size_t p = 0; p < particles; ++p) adj_start[p + 1] += adj_start[p];
        adj.resize(2 * size());
        std::vector<Index> fill(adj_start.begin(), adj_start.end() - 1);
        for (std::size_t c = 0; c < size(); ++c) {
            adj[fill[i[c]]++] = static_cast<Index>(2 * c);
            adj[fill[j[c]]++] = static_cast<Index>(2 * c + 1);
        }
    }
};

} // namespace vsl
