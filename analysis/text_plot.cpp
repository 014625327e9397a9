#include "analysis/text_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vsl::analysis {

std::string duration_text(double s) {
    if (!(s >= 0)) return "?";
    const long t = std::lround(s);
    char buf[32];
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, t / 60 % 60);
    else if (t >= 60)
        std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
    else
        std::snprintf(buf, sizeof buf, "%lds", t);
    return buf;
}

std::string progress_line(double fraction, double eta_s, const std::string& stage, int width) {
    fraction = std::clamp(fraction, 0.0, 1.0);
    const auto bar = static_cast<std::size_t>(std::max(width, 0));
    const auto filled = static_cast<std::size_t>(std::lround(fraction * static_cast<double>(bar)));
    // Appended rather than concatenated: GCC 12 warns (-Wrestrict) on the string temporaries.
    std::string line = "[";
    line.append(filled, '#').append(bar - filled, '-') += "]";
    char buf[32];
    std::snprintf(buf, sizeof buf, " %3d%%", static_cast<int>(std::floor(fraction * 100)));
    line += buf;
    line += "  ETA " + (eta_s >= 0 ? duration_text(eta_s) : std::string("?"));
    if (!stage.empty()) line += "  " + stage;
    return line;
}

std::string plot_curve(const std::vector<double>& x, const std::vector<double>& y,
                       const std::string& x_label, const std::string& y_label, int width,
                       int height) {
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
        if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
        x0 = std::min(x0, x[i]);
        x1 = std::max(x1, x[i]);
        y0 = std::min(y0, y[i]);
        y1 = std::max(y1, y[i]);
    }
    if (!(x0 < x1)) x1 = x0 + 1;
    if (!(y0 < y1)) y1 = y0 + 1;
    if (!std::isfinite(x0) || !std::isfinite(y0)) return "(no finite points to plot)\n";
    std::vector<std::string> grid(height, std::string(width, ' '));
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
        if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
        const int c = static_cast<int>(std::lround((x[i] - x0) / (x1 - x0) * (width - 1)));
        const int r = static_cast<int>(std::lround((y[i] - y0) / (y1 - y0) * (height - 1)));
        grid[height - 1 - r][c] = '*';
    }
    // axis labels: a rounding residue next to zero reads as 0
    auto label = [](double v, double span) { return std::abs(v) < 1e-9 * span ? 0.0 : v; };
    y0 = label(y0, y1 - y0);
    x0 = label(x0, x1 - x0);
    char buf[64];
    std::string out = y_label + "\n";
    for (int r = 0; r < height; ++r) {
        if (r == 0)
            std::snprintf(buf, sizeof buf, "%10.4g |", y1);
        else if (r == height - 1)
            std::snprintf(buf, sizeof buf, "%10.4g |", y0);
        else
            std::snprintf(buf, sizeof buf, "%10s |", "");
        out += buf + grid[r] + "\n";
    }
    out += std::string(11, ' ') + "+" + std::string(width, '-') + "\n";
    std::snprintf(buf, sizeof buf, "%-12.4g", x0);
    std::string axis = std::string(12, ' ') + buf;
    std::snprintf(buf, sizeof buf, "%12.4g", x1);
    const std::string right = buf;
    const int pad = 12 + width - static_cast<int>(axis.size()) - static_cast<int>(right.size()) + 1;
    axis += std::string(std::max(1, pad), ' ') + right;
    out += axis + "\n" + std::string(12 + width / 2 - static_cast<int>(x_label.size()) / 2, ' ') +
           x_label + "\n";
    return out;
}

} // namespace vsl::analysis
