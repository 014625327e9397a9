#include "analysis/calibration_errors.hpp"

#include "analysis/compare.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsl::analysis {

namespace {

/// The rows of (x, y) with x in [lo, hi].
Curve window(const std::string& label, const std::vector<double>& x, const std::vector<double>& y,
             double lo, double hi) {
    Curve c{label, {}, {}};
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
        if (x[i] >= lo && x[i] <= hi) {
            c.x.push_back(x[i]);
            c.y.push_back(y[i]);
        }
    return c;
}

double range_of(const std::vector<double>& v) {
    double lo = INFINITY, hi = -INFINITY;
    for (double x : v)
        if (std::isfinite(x)) {
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
    return hi > lo ? hi - lo : 1.0;
}

/// RMS of the simulated curve against the reference over eps1 in [lo, hi], over `scale`.
double error(const std::vector<double>& sx, const std::vector<double>& sy,
             const std::vector<double>& rx, const std::vector<double>& ry, double lo, double hi,
             double scale) {
    const Comparison c = compare_curves(
        {window("reference", rx, ry, lo, hi), window("job", sx, sy, lo, hi)}, 0, 100);
    return c.metrics[1].rms / scale;
}

} // namespace

nlohmann::json calibration_errors(const TestCurves& sim, const TestCurves& ref) {
    const double e_max = *std::max_element(ref.eps1.begin(), ref.eps1.end());
    const double e_min = *std::min_element(ref.eps1.begin(), ref.eps1.end());
    const double span = e_max - e_min;
    const double q_scale = range_of(ref.q_kPa), ev_scale = range_of(ref.eps_v);
    return {{"q", error(sim.eps1, sim.q_kPa, ref.eps1, ref.q_kPa, e_min, e_max, q_scale)},
            {"ev", error(sim.eps1, sim.eps_v, ref.eps1, ref.eps_v, e_min, e_max, ev_scale)},
            {"q_end",
             error(sim.eps1, sim.q_kPa, ref.eps1, ref.q_kPa, e_max - 0.3 * span, e_max, q_scale)},
            {"q_start",
             error(sim.eps1, sim.q_kPa, ref.eps1, ref.q_kPa, e_min, e_min + 0.3 * span, q_scale)}};
}

nlohmann::json fitted_curves(const TestCurves& sim, const TestCurves& ref, std::size_t points) {
    const Comparison q = compare_curves(
        {{"reference", ref.eps1, ref.q_kPa}, {"job", sim.eps1, sim.q_kPa}}, 0, points);
    const Comparison ev = compare_curves(
        {{"reference", ref.eps1, ref.eps_v}, {"job", sim.eps1, sim.eps_v}}, 0, points);
    return {{"eps1", q.grid},
            {"q_kPa", {{"ref", q.y[0]}, {"sim", q.y[1]}}},
            {"eps_v_grid", ev.grid},
            {"eps_v", {{"ref", ev.y[0]}, {"sim", ev.y[1]}}}};
}

} // namespace vsl::analysis
