#pragma once
// A sample snapshot (jobs/snapshot.hpp) as VTK XML unstructured grids (.vtu, ASCII), the files
// ParaView and OVITO open: one of the spheres (a vertex per sphere with its radius,
// coordination and mean stress, so a Glyph filter draws them to scale) and one of the contacts
// (a line per touching contact from centre to centre, its normal force and force vector as
// cell data: the force network, which a Tube filter scaled by normal_force_N draws).
#include "jobs/snapshot.hpp"

#include <string>

namespace vsl::analysis {

/// The spheres: points at the centres; point data radius_m, coordination, mean_stress_kPa, id.
std::string particles_vtu(const jobs::SampleSnapshot& s);
/// The contacts: two points per contact (the centre of i, the centre of j's periodic image, so
/// a contact across the cell's boundary is not drawn across the whole cell); cell data
/// normal_force_N, force_N (on j), i, j.
std::string contacts_vtu(const jobs::SampleSnapshot& s);

} // namespace vsl::analysis
