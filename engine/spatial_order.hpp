#pragma once
// Memory order that follows space: neighbours in the packing become neighbours in the arrays,
// so the contact and particle passes touch fewer cache lines (LAMMPS sorts atoms for the same
// reason). Applied once when a packing is made or imported; quasi-static tests barely mix it.
#include "engine/packing_io.hpp"

namespace vsl {

/// Reorders the spheres along a Morton (Z-order) curve of their reduced coordinates.
void sort_spatially(Packing& p);

} // namespace vsl
