#pragma once
// A small SVG chart for reports (docs/accuracy.md): points and polylines per series, with
// optional logarithmic axes and horizontal reference levels. No scripts, no external fonts.
#include <string>
#include <utility>
#include <vector>

namespace vsl::analysis {

struct SvgSeries {
    std::string label;
    std::vector<std::pair<double, double>> points; ///< joined in order; empty with a level
    double level = 0;                              ///< > 0 with no points: a dashed line at y
    bool joined = true;                            ///< false: markers only (a scatter)
};

struct SvgChart {
    std::string title, x_label, y_label;
    bool log_x = false, log_y = false;
    std::vector<SvgSeries> series;
};

/// The charts one below the other as one SVG document; points that a log axis cannot show
/// (<= 0) are left out.
std::string render_svg(const std::vector<SvgChart>& charts);

} // namespace vsl::analysis
