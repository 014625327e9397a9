#pragma once
// The cell controller: once per step it sets the velocity gradient from a per-component
// description, so that every element test is data, not code (after MercuryDPM's
// StressStrainControlBoundary and YADE's Peri3dController): the three normal components
// (axes) and, when drive_shear is on, the three shear components 23, 13, 12. Strains, rates and
// stresses are compression-positive, the shear ones too: the shear stress is the symmetric part
// of the (compression-positive) stress tensor's entry, the shear strain the engineering strain
// gamma_ij = 2 eps_ij of the compression-positive log strain, so that tau and gamma have one
// sign under a monotonic shear.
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

enum class ShearMode : std::uint8_t {
    strain_rate, ///< gamma_ij is driven at a given engineering shear strain rate
    stress,      ///< servo: the rate is chosen so that the shear stress sigma_ij = target
};

/// One shear component ij (i < j). It moves L's entry (j, i) only: the velocity along x_j grows
/// with x_i, the planes normal to x_i slide along x_j (a simple shear with x_i the "vertical"
/// axis), and d gamma_ij / dt = -(L_ij + L_ji) = -L_ji.
struct ShearControl {
    ShearMode mode = ShearMode::strain_rate;
    double strain_rate = 0.0; ///< 1/s (strain_rate mode), engineering shear strain rate
    double target = 0.0;      ///< Pa, sigma_ij at time target_time (stress mode)
    double target_rate = 0.0; ///< Pa/s
    double target_time = 0.0; ///< s
    double gain = 0.05;       ///< as CellController::gain, for this component
    double integral_gain = 0.01;
    double integral = 0.0; ///< accumulated error (Pa x steps)

    static ShearControl rate(double r) {
        ShearControl c;
        c.strain_rate = r;
        return c;
    }
    static ShearControl stress(double target_pa, double rate_pa_s = 0, double t0 = 0) {
        ShearControl c;
        c.mode = ShearMode::stress;
        c.target = target_pa;
        c.target_rate = rate_pa_s;
        c.target_time = t0;
        return c;
    }
    double target_at(double time) const { return target + target_rate * (time - target_time); }
};

/// The shear components in Voigt order (23, 13, 12): their axes i < j.
inline constexpr int shear_axes[3][2] = {{1, 2}, {0, 2}, {0, 1}};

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
    /// Per axis, the gain of its stress servo; 0: `gain`. Kept apart from AxisControl, which a
    /// path replaces at each turn of its loading, so that a stated gain survives the turns.
    Vec3 axis_gain = Vec3::Zero();
    /// Whether the controller sets L's off-diagonal (the shear components) too; off, it leaves
    /// them as they are (zero unless set by hand), and the diagonal controls run alone.
    bool drive_shear = false;
    std::array<ShearControl, 3> shear{}; ///< 23, 13, 12

    /// Every problem with the description (field names as in job specs).
    std::vector<std::string> validate() const;

    /// Principal strain rates (compression-positive) for the current stresses and the affine
    /// stiffness matrix C (dsigma_aa = C_ab deps_b).
    /// Updates the servos' integral terms.
    Vec3 rates(const Vec3& principal_stress, const Mat3& stiffness, double time, double dt);
    /// Engineering shear strain rates (23, 13, 12) for the shear stresses (23, 13, 12) and the
    /// affine shear moduli G (d sigma_ij / d gamma_ij). Each component is servoed on its own:
    /// the affine coupling of shear and normal components vanishes for an isotropic packing,
    /// and the integral action takes up what an anisotropic one adds.
    Vec3 shear_rates(const Vec3& shear_stress, const Vec3& moduli, double time, double dt);
    /// A shear component driven toward a stress (and the shear drive on).
    bool has_shear_stress_servo() const;
    /// Any component, normal or shear, driven toward a stress: the affine moduli are needed.
    bool has_stress_servo() const;
};

} // namespace vsl
