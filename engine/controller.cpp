#include "engine/controller.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace vsl {

std::vector<std::string> CellController::validate() const {
    std::vector<std::string> p;
    const char* names[3] = {"axes[0]", "axes[1]", "axes[2]"};
    for (int a = 0; a < 3; ++a) {
        const auto& ax = axes[a];
        if (ax.mode == AxisMode::follow) {
            for (int b = 0; b < 3; ++b)
                if (ax.follow[b] != 0 && axes[b].mode == AxisMode::follow)
                    p.push_back(std::string(names[a]) + ".follow may only name non-follow axes");
        }
        if (ax.mode == AxisMode::stress && ax.weights.squaredNorm() == 0)
            p.push_back(std::string(names[a]) + ".weights must not be all zero");
        if (!std::isfinite(ax.strain_rate) || std::abs(ax.strain_rate) > 1e6)
            p.push_back(std::string(names[a]) + ".strain_rate must be finite, |rate| <= 1e6 1/s");
    }
    if (!(max_strain_rate > 0 && std::isfinite(max_strain_rate)))
        p.push_back("max_strain_rate must be > 0 1/s");
    if (!(gain > 0 && gain <= 1)) p.push_back("gain must be in (0, 1]");
    for (int a = 0; a < 3; ++a)
        if (!(axis_gain[a] >= 0 && axis_gain[a] <= 1))
            p.push_back(std::string("axis_gain[") + std::to_string(a) + "] must be in [0, 1]");
    for (int k = 0; k < 3; ++k) {
        const ShearControl& c = shear[k];
        const std::string name = std::string("shear[") + std::to_string(k) + "]";
        if (!std::isfinite(c.strain_rate) || std::abs(c.strain_rate) > 1e6)
            p.push_back(name + ".strain_rate must be finite, |rate| <= 1e6 1/s");
        if (!(c.gain > 0 && c.gain <= 1)) p.push_back(name + ".gain must be in (0, 1]");
        if (!(c.integral_gain >= 0 && c.integral_gain <= 1))
            p.push_back(name + ".integral_gain must be in [0, 1]");
    }
    if (stiffness_every < 1) p.push_back("stiffness_every must be >= 1");
    return p;
}

Vec3 CellController::rates(const Vec3& sigma, const Mat3& stiffness, double time, double dt) {
    // Primary rates p: known for strain-rate axes, unknown (u) for stress axes; follow axes are
    // eps_dot = E p with E's follow rows holding the coefficients.
    Mat3 e = Mat3::Identity();
    Vec3 known = Vec3::Zero();
    int stress_axes[3], ns = 0;
    for (int a = 0; a < 3; ++a) {
        if (axes[a].mode == AxisMode::follow) {
            e.row(a) = axes[a].follow.transpose();
        } else if (axes[a].mode == AxisMode::strain_rate) {
            known[a] = axes[a].strain_rate;
        } else {
            stress_axes[ns++] = a;
        }
    }
    Vec3 p = known;
    if (ns > 0) {
        const Mat3 ce = stiffness * e;
        Eigen::MatrixXd m(ns, ns);
        Eigen::VectorXd rhs(ns);
        for (int r = 0; r < ns; ++r) {
            auto& ax = axes[stress_axes[r]];
            const double err = ax.target_at(time) - ax.weights.dot(sigma);
            ax.integral += err;
            const double g = axis_gain[stress_axes[r]] > 0 ? axis_gain[stress_axes[r]] : gain;
            rhs[r] = g * (err + integral_gain * ax.integral) / dt + ax.target_rate -
                     ax.weights.dot(ce * known);
            for (int c = 0; c < ns; ++c) m(r, c) = ax.weights.dot(ce.col(stress_axes[c]));
        }
        Eigen::VectorXd u;
        const Eigen::FullPivLU<Eigen::MatrixXd> lu(m);
        const bool solvable =
            lu.rank() == ns && std::abs(m.determinant()) > 1e-12 * std::pow(m.norm() + 1e-300, ns);
        if (solvable) {
            u = lu.solve(rhs);
        } else {
            // No stiffness yet (a cloud without contacts): move toward the target at full rate.
            u.resize(ns);
            for (int r = 0; r < ns; ++r) {
                const auto& ax = axes[stress_axes[r]];
                const double err = ax.target_at(time) - ax.weights.dot(sigma);
                const double sign = ax.weights[stress_axes[r]] >= 0 ? 1.0 : -1.0;
                u[r] = err > 0 ? sign * max_strain_rate : -sign * max_strain_rate;
            }
        }
        for (int r = 0; r < ns; ++r)
            p[stress_axes[r]] = std::clamp(u[r], -max_strain_rate, max_strain_rate);
    }
    return e * p;
}

Vec3 CellController::shear_rates(const Vec3& tau, const Vec3& moduli, double time, double dt) {
    Vec3 r = Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
        ShearControl& c = shear[k];
        if (c.mode == ShearMode::strain_rate) {
            r[k] = c.strain_rate;
            continue;
        }
        // As the normal servo: a fraction of the error a step against the affine modulus (an
        // upper bound of the true one), integral action, and the target's own rate.
        const double err = c.target_at(time) - tau[k];
        c.integral += err;
        const double u =
            moduli[k] > 0
                ? (c.gain * (err + c.integral_gain * c.integral) / dt + c.target_rate) / moduli[k]
                : (err > 0 ? max_strain_rate : -max_strain_rate);
        r[k] = std::clamp(u, -max_strain_rate, max_strain_rate);
    }
    return r;
}

bool CellController::has_shear_stress_servo() const {
    return drive_shear && std::any_of(shear.begin(), shear.end(), [](const ShearControl& c) {
               return c.mode == ShearMode::stress;
           });
}

bool CellController::has_stress_servo() const {
    return has_shear_stress_servo() ||
           std::any_of(axes.begin(), axes.end(),
                       [](const AxisControl& a) { return a.mode == AxisMode::stress; });
}

} // namespace vsl
