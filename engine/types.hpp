#pragma once
// Basic numeric types of the engine. SI units everywhere; stresses and strains are
// compression-positive (geomechanics convention) unless a name says otherwise.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cstdint>

namespace vsl {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index = std::int32_t;

constexpr double pi = 3.14159265358979323846;

} // namespace vsl
