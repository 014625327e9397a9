#pragma once
// Terminal output: a progress bar line and a small character plot of a curve.
#include <string>
#include <vector>

namespace vsl::analysis {

/// "[########------------]  40%  ETA 1m05s  shearing" (eta_s < 0: unknown).
std::string progress_line(double fraction, double eta_s, const std::string& stage, int width = 30);

/// "1h02m", "3m05s", "12s".
std::string duration_text(double seconds);

/// y(x) drawn with '*' on a width x height character grid, with axis ranges labelled.
std::string plot_curve(const std::vector<double>& x, const std::vector<double>& y,
                       const std::string& x_label, const std::string& y_label, int width = 64,
                       int height = 18);

} // namespace vsl::analysis
