#pragma once
// Comparing curves of jobs and references against a chosen reference curve. When x is monotonic
// along every curve they are functions y(x): each is resampled (linear interpolation) on a common
// grid over the x range all curves share. Otherwise (a stress path q-p' that loops, a cyclic
// test) they are paths, measured by their distance from each other.
#include <cstddef>
#include <string>
#include <vector>

namespace vsl::analysis {

struct Curve {
    std::string label; ///< e.g. "job 3", "ref 1"
    std::vector<double> x, y;
};

/// Function mode: errors of y on the grid. Path mode: distances between the paths in the plane
/// scaled by the reference's extent on each axis (so 0.05 reads "5 % of the reference's range"),
/// measured from each curve's points to the other polyline, both ways.
struct CurveMetrics {
    double rms = 0;     ///< function: sqrt(mean((y - y_ref)^2)); path: RMS distance
    double max_abs = 0; ///< function: max |y - y_ref|; path: the largest distance (Hausdorff)
    double error_at_peak =
        0;             ///< function: y - y_ref where y_ref is largest; path: max y - max y_ref
    double peak_x = 0; ///< where this curve is largest (on the grid, or along the path)
    double peak_y = 0;
};

enum class CompareMode { function, path };

struct Comparison {
    CompareMode mode = CompareMode::function;
    std::vector<double> grid;           ///< function mode only
    std::vector<std::vector<double>> y; ///< y[curve][grid point]; function mode only
    std::vector<CurveMetrics> metrics;  ///< per curve (the reference's own are zero)
    std::size_t reference = 0;
};

/// Rows with a non-finite x or y are dropped; each curve then needs two distinct points. When x is
/// monotonic along every curve (either direction), `points` >= 2 grid points span the x range all
/// curves cover; otherwise the curves are compared as paths, each resampled at `points` points
/// evenly spaced along its length. Throws std::invalid_argument naming the curve when this cannot
/// be done.
Comparison compare_curves(const std::vector<Curve>& curves, std::size_t reference,
                          std::size_t points);

/// y(x) of a curve (monotonic non-decreasing x, at least two points) at each of `at`
/// (clamped to the ends).
std::vector<double> resample(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& at);

} // namespace vsl::analysis
