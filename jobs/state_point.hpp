#pragma once
// The macroscopic state of a sample between steps, in the units of results (kPa for stresses),
// and the columns every element-test series carries.
#include "engine/scene.hpp"

#include <string>
#include <vector>

namespace vsl::jobs {

struct StatePoint {
    double time = 0;         ///< s since the test started
    Vec3 eps = Vec3::Zero(); ///< principal log strains from the test's reference, compression +
    double eps_v = 0;
    Vec3 sigma = Vec3::Zero(); ///< principal stresses, Pa, compression +
    /// Shear components (23, 13, 12): the stress tensor's symmetric part, Pa, and the
    /// engineering shear strains gamma_ij = 2 eps_ij, both compression-positive
    /// (engine/controller.hpp).
    Vec3 tau = Vec3::Zero(), gamma = Vec3::Zero();
    double p = 0, q = 0; ///< Pa; q = s1 - (s2 + s3)/2 (negative in extension)
    double i2 = 0;       ///< sqrt(tr s^2), Eq. 16, Pa
    double lode_deg = 0; ///< Lode angle of Eq. 17
    double b = 0;        ///< (s2 - s3)/(s1 - s3), Eq. 13
    double e = 0, n = 0, z = 0, zm = 0;
    double phi_mob_deg = 0; ///< asin((s_max - s_min)/(s_max + s_min))
    double inertial = 0, unbalanced = 0;
};

StatePoint measure_state(const Scene& s, double t0, double reference_rate);

/// Columns of the main series of element tests.
const std::vector<std::string>& test_columns();
/// The row for those columns; du is the equivalent excess pore pressure (undrained), cycle the
/// cycle count (cyclic).
std::vector<double> test_row(const StatePoint& sp, double du, double cycle);

} // namespace vsl::jobs
