#pragma once
// The cell controller: once per step it sets the diagonal of the velocity gradient from a
// per-axis description, so that every element test is data, not code (after MercuryDPM's
// StressStrainControlBoundary). Strains, rates and stresses are compression-positive.
#include "engine/types.hpp"

#include <array>
#include <string>
#include <vector>

namespace vsl {

enum class AxisMode : std::uint8_t {
    strain_rate, ///< the axis is driven at a given strain rate
    stress,      ///< servo: the axis rate is chosen so that weights . (s11, s22, s33) = target
    follow,      ///< the axis rate is a linear combination of the other axes' rates
};

struct AxisControl {
    AxisMode mode = AxisMode::strain_rate;
    double strain_rate = 0.0;    ///< 1/s (strain_rate mode)
    Vec3 weights = Vec3::Zero(); ///< stress mode: the controlled combination of principal stresses
    double target = 0.0;         ///< Pa, value of the combination at time target_time
    double target_rate = 0.0;    ///< Pa/s: the target moves linearly in time (stress-rate paths)
    double target_time = 0.0;    ///< s, time at which `target` holds
    Vec3 follow = Vec3::Zero();  ///< follow mode: rate = follow . (rates of the non-follow axes)
    double integral = 0.0;       ///< stress mode: accumulated error (Pa x steps), integral action

    static AxisControl rate(double r) { return {AxisMode::strain_rate, r}; }
    static AxisControl stress_on_axis(int axis, double target_pa, double rate_pa_s = 0,
                                      double t0 = 0) {
        AxisControl a;
        a.mode = AxisMode::stress;
        a.weights[axis] = 1.0;
        a.target = target_pa;
        a.target_rate = rate_pa_s;
        a.target_time = t0;
        return a;
    }
    static AxisControl combination(const Vec3& w, double target_pa, double rate_pa_s = 0,
                                   double t0 = 0) {
        AxisControl a;
        a.mode = AxisMode::stress;
        a.weights = w;
        a.target = target_pa;
        a.target_rate = rate_pa_s;
        a.target_time = t0;
        return a;
    }
    static AxisControl following(const Vec3& coefficients) {
        AxisControl a;
        a.mode = AxisMode::follow;
        a.follow = coefficients;
        return a;
    }

    double target_at(double time) const { return target + target_rate * (time - target_time); }
};

struct CellController {
    bool enabled = false;
    std::array<AxisControl, 3> axes{};
    double max_strain_rate = 1.0; ///< cap on |rate| of servo-controlled axes, 1/s
    /// Fraction of the stress error the servo aims to remove per step, measured against the
    /// affine stiffness (an upper bound of the real one, so the true correction is smaller).
    double gain = 0.05;
    /// Integral action per step relative to gain: removes the steady error a proportional servo
    /// leaves while the sample dilates or contracts plastically at a steady rate.
    double integral_gain = 0.01;
    int stiffness_every = 10; ///< steps between refreshes of the affine stiffness estimate

    /// Every problem with the description (field names as in job specs).
    std::vector<std::string> validate() const;

    /// Principal strain rates (compression-positive) for the current stresses and the affine
    /// stiffness matrix C (dsigma_aa = C_ab deps_b).
    /// Updates the servos' integral terms.
    Vec3 rates(const Vec3& principal_stress, const Mat3& stiffness, double time, double dt);
};

} // namespace vsl
