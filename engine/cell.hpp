#pragma once
// The periodic parallelepiped cell. H's columns are the cell edge vectors; the cell deforms
// homogeneously with the velocity gradient L: dH/dt = L H. A particle's velocity is the affine
// part L x plus its own fluctuating velocity.
#include "engine/types.hpp"

#include <array>

namespace vsl {

struct Cell {
    Mat3 h = Mat3::Identity();
    Mat3 h_ref = Mat3::Identity(); ///< reference shape for strains (set when a test starts)
    Mat3 vel_grad = Mat3::Zero();  ///< L, 1/s (tension-positive, as a kinematic quantity)

    double volume() const { return h.determinant(); }
    Mat3 inverse() const { return h.inverse(); }

    /// Width of the cell across each pair of opposite faces (distance between the planes).
    Vec3 face_widths() const;

    /// Logarithmic (Hencky) strain from h_ref to h, compression-positive:
    /// eps = -1/2 ln(F F^T) with F = h h_ref^-1.
    Mat3 log_strain() const;

    /// Cartesian image shifts H k for k in {-1,0,1}^3, indexed by shift_index().
    std::array<Vec3, 27> shift_vectors() const;

    static constexpr int shift_index(int kx, int ky, int kz) {
        return (kx + 1) * 9 + (ky + 1) * 3 + (kz + 1);
    }
    static constexpr int zero_shift = 13;
    static constexpr int negate_shift(int s) { return 26 - s; }
};

} // namespace vsl
