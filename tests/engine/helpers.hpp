#pragma once
#include "engine/cloud.hpp"
#include "engine/measure.hpp"
#include "engine/packing_io.hpp"
#include "engine/scene.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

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

/// A packing of the regression suite (regress/suite/samples/NAME: 300 spheres at 300 kPa) in a
/// scene with the given contact law.
inline Scene suite_sample(const std::string& name, const ContactParams& cp,
                          const IntegratorParams& ip = {}) {
    std::ifstream f(std::string(VSL_SOURCE_DIR) + "/regress/suite/samples/" + name);
    if (!f) throw std::runtime_error("no suite sample " + name);
    std::stringstream text;
    text << f.rdbuf();
    const Packing p = parse_packing(text.str());
    Cell cell;
    cell.h = p.h;
    cell.h_ref = p.h;
    return Scene(cell, p.positions, p.radii, cp, ip);
}

/// Isotropic compression at a constant strain rate (compression-positive), by the controller.
inline void set_isotropic_rate(Scene& s, double rate) {
    s.controller.enabled = true;
    for (auto& a : s.controller.axes) a = AxisControl::rate(rate);
}

} // namespace vsl::test
