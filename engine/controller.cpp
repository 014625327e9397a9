#include "engine/controller.hpp"

#include <Eigen/Dense>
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
            rhs[r] = gain * (err + integral_gain * ax.integral) / dt + ax.target_rate -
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

} // namespace vsl
