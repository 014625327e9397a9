#pragma once
// Particle state as structure-of-arrays: the hot loops touch only the arrays they need.
#include "engine/types.hpp"

#include <vector>

namespace vsl {

struct Particles {
    // Hot state, advanced every step.
    std::vector<Vec3> pos;    ///< m, Cartesian (wrapped into the cell at each neighbour rebuild)
    std::vector<Vec3> vel;    ///< fluctuating velocity (total minus L x), m/s
    std::vector<Vec3> angvel; ///< rad/s
    std::vector<Vec3> force;  ///< net contact force of the last step, N
    std::vector<Vec3> torque; ///< net contact torque of the last step, N m
    std::vector<Vec3> drift;  ///< fluctuating displacement since the last neighbour rebuild
    // Constant per particle (recomputed when density or its scaling changes).
    std::vector<double> radius;
    std::vector<double> inv_mass;
    std::vector<double> inv_inertia;

    std::size_t size() const { return radius.size(); }

    void resize(std::size_t n) {
        pos.resize(n);
        vel.assign(n, Vec3::Zero());
        angvel.assign(n, Vec3::Zero());
        force.assign(n, Vec3::Zero());
        torque.assign(n, Vec3::Zero());
        drift.assign(n, Vec3::Zero());
        radius.resize(n);
        inv_mass.resize(n);
        inv_inertia.resize(n);
    }

    /// Solid sphere masses and moments of inertia (2/5 m r^2, times `rotational_scale`) from a
    /// density and a scale factor of both.
    void set_masses(double density, double scale, double rotational_scale) {
        for (std::size_t k = 0; k < size(); ++k) {
            const double r = radius[k];
            const double m = scale * density * 4.0 / 3.0 * pi * r * r * r;
            inv_mass[k] = 1.0 / m;
            inv_inertia[k] = 1.0 / (rotational_scale * 0.4 * m * r * r);
        }
    }

    double mass(std::size_t k) const { return 1.0 / inv_mass[k]; }
    double inertia(std::size_t k) const { return 1.0 / inv_inertia[k]; }
};

} // namespace vsl
