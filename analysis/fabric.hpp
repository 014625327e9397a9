#pragma once
// The fabric of a sample's contact network (a snapshot, jobs/snapshot.hpp): the rose of its
// contact normals in a plane (the polar histogram DEM papers draw beside a sample) and the
// fabric tensor F = <n (x) n> (Satake 1982), whose deviator says how the contacts lean toward
// the loading axis: a triaxial test's rose grows along eps1 as it is sheared.
#include "jobs/snapshot.hpp"

#include <string>
#include <vector>

namespace vsl::analysis {

struct ContactRose {
    int axis_a = 0, axis_b = 1; ///< the plane: its angle runs from axis a toward axis b
    /// Per bin of the angle over [0, 180 deg) (a normal and its opposite are one direction):
    /// the fraction of the contacts and of their total normal force whose normal, projected on
    /// the plane, falls in it. A normal along the third axis has no angle: left out.
    std::vector<double> count_fraction, force_fraction;
    std::size_t contacts = 0;   ///< those counted
    Mat3 fabric = Mat3::Zero(); ///< <n (x) n> over the touching contacts (trace 1)
    /// (F_aa - F_bb) / (F_aa + F_bb) of the plane's axes: 0 for an isotropic network
    double anisotropy = 0;
};

/// The rose of `s`'s touching contacts in the plane of axes a, b (0..2, distinct) with `bins`
/// bins (2..180). Throws std::invalid_argument for other arguments.
ContactRose contact_rose(const jobs::SampleSnapshot& s, int axis_a, int axis_b, int bins);

} // namespace vsl::analysis
