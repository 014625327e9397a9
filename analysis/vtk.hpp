#pragma once
// A sample snapshot (jobs/snapshot.hpp) as VTK XML unstructured grids (.vtu, ASCII), the files
// ParaView and OVITO open: one of the spheres (a vertex per sphere with its radius,
// coordination and mean stress, so a Glyph filter draws them to scale) and one of the contacts
// (a line per touching contact from centre to centre, its normal force and force vector as
// cell data: the force network, which a Tube filter scaled by normal_force_N draws).
#include "jobs/snapshot.hpp"

#include <string>
#include <vector>

namespace vsl::analysis {

/// The spheres: points at the centres; point data radius_m, coordination, mean_stress_kPa, id,
/// angular_velocity_rad_s, and displacement_m when given (since the series' first state).
std::string particles_vtu(const jobs::SampleSnapshot& s,
                          const std::vector<Vec3>* displacement = nullptr);
/// The contacts: two points per contact (the centre of i, the centre of j's periodic image, so
/// a contact across the cell's boundary is not drawn across the whole cell); cell data
/// normal_force_N, force_N (on j), i, j.
std::string contacts_vtu(const jobs::SampleSnapshot& s);

/// A ParaView data-set collection (.pvd): the files of a series of states, each at its time
/// (here the axial strain, which orders and labels a test's states better than seconds do).
struct PvdEntry {
    double time = 0;
    std::string file; ///< relative to the .pvd
};
std::string pvd_collection(const std::vector<PvdEntry>& entries);

} // namespace vsl::analysis
