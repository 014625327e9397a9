#pragma once
#include "engine/cloud.hpp"
#include "engine/measure.hpp"
#include "engine/scene.hpp"

namespace vsl::test {

/// Two spheres along x in a large cubic cell, the second at distance `dist` from the first.
inline Scene two_spheres(double r1, double r2, double dist, ContactParams cp = {},
                         IntegratorParams ip = {}, double side = 0.0) {
    if (side == 0.0) side = 20 * (r1 + r2);
    Cell cell;
    cell.h = Mat3::Identity() * side;
    cell.h_ref = cell.h;
    const Vec3 c(0.5 * side, 0.5 * side, 0.5 * side);
    return Scene(cell, {c, c + Vec3(dist, 0, 0)}, {r1, r2}, cp, ip);
}

/// A random loose cloud of Hostun RF sand.
inline Scene cloud_scene(std::size_t n, double porosity, ContactParams cp = {},
                         IntegratorParams ip = {}, std::uint64_t seed = 7) {
    Rng rng(seed);
    const Packing p = random_cloud(n, SizeDistribution::hostun_rf(), porosity, rng);
    Cell cell;
    cell.h = p.h;
    cell.h_ref = p.h;
    Scene s(cell, p.positions, p.radii, cp, ip);
    s.rng = rng;
    return s;
}

/// Isotropic compression at a constant strain rate (compression-positive), by the controller.
inline void set_isotropic_rate(Scene& s, double rate) {
    s.controller.enabled = true;
    for (auto& a : s.controller.axes) a = AxisControl::rate(rate);
}

} // namespace vsl::test
