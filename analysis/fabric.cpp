#include "analysis/fabric.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsl::analysis {

ContactRose contact_rose(const jobs::SampleSnapshot& s, int axis_a, int axis_b, int bins) {
    if (axis_a < 0 || axis_a > 2 || axis_b < 0 || axis_b > 2 || axis_a == axis_b)
        throw std::invalid_argument("the plane's axes must be two distinct of 0, 1, 2");
    if (bins < 2 || bins > 180) throw std::invalid_argument("bins must be in [2, 180]");
    ContactRose r;
    r.axis_a = axis_a;
    r.axis_b = axis_b;
    r.count_fraction.assign(bins, 0.0);
    r.force_fraction.assign(bins, 0.0);
    double force_sum = 0;
    std::size_t touching = 0;
    for (const jobs::SnapshotContact& c : s.contacts) {
        const double d = c.branch.norm();
        if (!(d > 0)) continue;
        const Vec3 n = c.branch / d;
        r.fabric += n * n.transpose();
        ++touching;
        const double x = n[axis_a], y = n[axis_b];
        // within 1e-9 of the third axis the projected angle is noise: no direction in the plane
        if (std::hypot(x, y) < 1e-9) continue;
        double angle = std::atan2(y, x); // (-pi, pi]
        if (angle < 0) angle += pi;
        if (angle >= pi) angle -= pi;
        const int bin = std::min(bins - 1, static_cast<int>(angle / pi * bins));
        r.count_fraction[bin] += 1;
        // tension (adhesion) is a force too: the rose weighs how much force each direction
        // carries, of either sign
        const double f = std::abs(c.normal_force);
        r.force_fraction[bin] += f;
        force_sum += f;
        ++r.contacts;
    }
    for (int k = 0; k < bins; ++k) {
        if (r.contacts) r.count_fraction[k] /= double(r.contacts);
        if (force_sum > 0) r.force_fraction[k] /= force_sum;
    }
    if (touching) r.fabric /= double(touching);
    const double fa = r.fabric(axis_a, axis_a), fb = r.fabric(axis_b, axis_b);
    r.anisotropy = fa + fb > 0 ? (fa - fb) / (fa + fb) : 0.0;
    return r;
}

} // namespace vsl::analysis
