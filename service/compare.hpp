#pragma once
// Comparing curves y(x) of jobs and references: each is resampled (linear interpolation) on a
// common grid over the x range all curves share, and measured against a chosen reference curve.
#include <cstddef>
#include <string>
#include <vector>

namespace vsl::service {

struct Curve {
    std::string label; ///< e.g. "job 3", "ref 1"
    std::vector<double> x, y;
};

struct CurveMetrics {
    double rms = 0;           ///< sqrt(mean((y - y_ref)^2)) over the grid
    double max_abs = 0;       ///< max |y - y_ref| over the grid
    double error_at_peak = 0; ///< y - y_ref at the grid point where y_ref is largest
    double peak_x = 0;        ///< where this curve is largest on the grid
    double peak_y = 0;
};

struct Comparison {
    std::vector<double> grid;
    std::vector<std::vector<double>> y; ///< y[curve][grid point]
    std::vector<CurveMetrics> metrics;  ///< per curve (the reference's own are zero)
    std::size_t reference = 0;
};

/// Rows with a non-finite x or y are dropped; x must then be monotonic along each curve (either
/// direction) with at least two distinct values. `points` >= 2 grid points span the x range all
/// curves cover. Throws std::invalid_argument naming the curve when this cannot be done.
Comparison compare_curves(const std::vector<Curve>& curves, std::size_t reference,
                          std::size_t points);

/// y(x) of a curve (monotonic non-decreasing x, at least two points) at each of `at`
/// (clamped to the ends).
std::vector<double> resample(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& at);

} // namespace vsl::service
