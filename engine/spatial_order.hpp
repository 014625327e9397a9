#pragma once
// Memory order that follows space: neighbours in the packing become neighbours in the arrays,
// so the contact and particle passes touch fewer cache lines (LAMMPS sorts atoms for the same
// reason). Applied once when a packing is made or imported; quasi-static tests barely mix it.
//
// The order is slab by slab along the cell's third axis, and along a Morton (Z-order) curve in
// each slab. Threads take contiguous runs of particles, so a run is a stack of whole slabs
// (nearly) and the particles next to another thread's run lie at the ends of its range, in a
// few contiguous stretches of memory, not spread over all of it as in a plain Morton order:
// with two threads on far-apart CPUs the lines that cross between them each step are then read
// in streams. The slab count does not depend on the thread count, so neither does the order
// (and with it every sum).
#include "engine/packing_io.hpp"

namespace vsl {

/// log2 of the number of slabs.
constexpr int slab_bits = 4;

/// Reorders the spheres slab by slab along the third reduced coordinate, and along a Morton
/// curve of the reduced coordinates in each slab.
void sort_spatially(Packing& p);

} // namespace vsl
