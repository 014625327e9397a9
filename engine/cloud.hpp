#pragma once
// A random cloud of non-overlapping spheres in a cubic periodic cell: the starting point of the
// paper's sample generation (section 4.1, step 1).
#include "engine/packing_io.hpp"
#include "engine/psd.hpp"

namespace vsl {

/// n spheres with radii from the distribution, placed uniformly at random without overlap at the
/// given porosity (random sequential addition, largest first). Throws std::invalid_argument if
/// the porosity is too low for random addition (below 0.6).
Packing random_cloud(std::size_t n, const SizeDistribution& psd, double porosity, Rng& rng);

} // namespace vsl
