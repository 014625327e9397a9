#include "engine/cell.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace vsl {

Vec3 Cell::face_widths() const {
    const double v = std::abs(volume());
    const Vec3 a = h.col(0), b = h.col(1), c = h.col(2);
    return {v / b.cross(c).norm(), v / c.cross(a).norm(), v / a.cross(b).norm()};
}

Mat3 Cell::log_strain() const {
    const Mat3 f = h * h_ref.inverse();
    const Mat3 b = f * f.transpose();
    Eigen::SelfAdjointEigenSolver<Mat3> eig(b);
    const Vec3 l = eig.eigenvalues().array().log().matrix();
    return -0.5 * eig.eigenvectors() * l.asDiagonal() * eig.eigenvectors().transpose();
}

std::array<Vec3, 27> Cell::shift_vectors() const {
    std::array<Vec3, 27> s;
    for (int kx = -1; kx <= 1; ++kx)
        for (int ky = -1; ky <= 1; ++ky)
            for (int kz = -1; kz <= 1; ++kz) s[shift_index(kx, ky, kz)] = h * Vec3(kx, ky, kz);
    return s;
}

} // namespace vsl
