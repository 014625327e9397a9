#include "analysis/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace vsl::analysis {

namespace {

constexpr double chart_width = 760, chart_height = 480, margin_left = 80, margin_right = 250,
                 margin_top = 40, margin_bottom = 60;
const char* const series_colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                      "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};

std::string fmt(const char* pattern, double a, double b = 0, double c = 0, double d = 0) {
    char buf[160];
    std::snprintf(buf, sizeof buf, pattern, a, b, c, d);
    return buf;
}

std::string escape(const std::string& s) {
    std::string out;
    for (char ch : s) {
        if (ch == '<')
            out += "&lt;";
        else if (ch == '>')
            out += "&gt;";
        else if (ch == '&')
            out += "&amp;";
        else
            out += ch;
    }
    return out;
}

/// One axis: value -> pixel, with its ticks.
struct Axis {
    bool log = false;
    double lo = 0, hi = 1, p0 = 0, p1 = 1;

    double t(double v) const { return log ? std::log10(v) : v; }
    double pixel(double v) const { return p0 + (t(v) - t(lo)) / (t(hi) - t(lo)) * (p1 - p0); }
    std::vector<double> ticks() const {
        std::vector<double> out;
        if (log) {
            for (double e = std::floor(std::log10(lo)); e <= std::ceil(std::log10(hi)); ++e)
                if (std::pow(10, e) >= lo * 0.999 && std::pow(10, e) <= hi * 1.001)
                    out.push_back(std::pow(10, e));
            return out;
        }
        const double step = std::pow(10, std::floor(std::log10((hi - lo) / 4)));
        for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step)
            out.push_back(v);
        return out;
    }
    void fit(double a, double b) {
        lo = a;
        hi = b;
        if (log) {
            lo = std::pow(10, std::floor(std::log10(lo)));
            hi = std::pow(10, std::ceil(std::log10(hi)));
        } else if (hi - lo < 1e-300) {
            lo -= 1;
            hi += 1;
        }
    }
};

/// One chart as an SVG group at vertical offset `top`.
std::string render_panel(const SvgChart& chart, double top) {
    auto shown = [](bool log, double v) { return std::isfinite(v) && (!log || v > 0); };
    double x0 = std::numeric_limits<double>::max(), x1 = -x0, y0 = x0, y1 = -x0;
    for (const SvgSeries& s : chart.series) {
        for (auto [x, y] : s.points) {
            if (!shown(chart.log_x, x) || !shown(chart.log_y, y)) continue;
            x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
        if (s.points.empty() && shown(chart.log_y, s.level))
            y0 = std::min(y0, s.level), y1 = std::max(y1, s.level);
    }
    std::string svg = fmt("<g transform=\"translate(0,%g)\">\n", top);
    svg += fmt("<text x=\"%g\" y=\"24\" font-size=\"15\">", margin_left) + escape(chart.title) +
           "</text>\n";
    if (x0 > x1 || y0 > y1) return svg + "<text x=\"300\" y=\"240\">no data</text>\n</g>\n";
    Axis ax{chart.log_x, 0, 1, margin_left, chart_width - margin_right};
    Axis ay{chart.log_y, 0, 1, chart_height - margin_bottom, margin_top};
    ax.fit(x0, x1);
    ay.fit(y0, y1);
    svg +=
        fmt("<rect x=\"%g\" y=\"%g\" width=\"%g\" height=\"%g\" fill=\"none\" stroke=\"#444\"/>\n",
            margin_left, margin_top, chart_width - margin_right - margin_left,
            chart_height - margin_bottom - margin_top);
    for (double v : ax.ticks())
        svg += fmt("<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"#ddd\"/>", ax.pixel(v),
                   margin_top, ax.pixel(v), chart_height - margin_bottom) +
               fmt("<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">%g</text>\n", ax.pixel(v),
                   chart_height - margin_bottom + 16, v);
    for (double v : ay.ticks())
        svg += fmt("<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"#ddd\"/>", margin_left,
                   ay.pixel(v), chart_width - margin_right, ay.pixel(v)) +
               fmt("<text x=\"%g\" y=\"%g\" text-anchor=\"end\">%g</text>\n", margin_left - 6,
                   ay.pixel(v) + 4, v);
    svg += fmt("<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">",
               (margin_left + chart_width - margin_right) / 2, chart_height - 18) +
           escape(chart.x_label) + "</text>\n";
    svg += fmt("<text transform=\"translate(18,%g) rotate(-90)\" text-anchor=\"middle\">",
               (margin_top + chart_height - margin_bottom) / 2) +
           escape(chart.y_label) + "</text>\n";
    for (std::size_t i = 0; i < chart.series.size(); ++i) {
        const SvgSeries& s = chart.series[i];
        const std::string colour = series_colours[i % std::size(series_colours)];
        const double legend_y = margin_top + 14 + 16 * double(i);
        if (s.points.empty()) {
            if (!shown(chart.log_y, s.level)) continue;
            svg += fmt("<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" ", margin_left,
                       ay.pixel(s.level), chart_width - margin_right, ay.pixel(s.level)) +
                   "stroke=\"" + colour + "\" stroke-dasharray=\"6 4\"/>\n";
        } else {
            std::string path;
            for (auto [x, y] : s.points) {
                if (!shown(chart.log_x, x) || !shown(chart.log_y, y)) continue;
                path += fmt("%.1f,%.1f ", ax.pixel(x), ay.pixel(y));
                svg += fmt("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" ", ax.pixel(x), ay.pixel(y)) +
                       "fill=\"" + colour + "\"/>\n";
            }
            if (s.joined)
                svg +=
                    "<polyline fill=\"none\" stroke=\"" + colour + "\" points=\"" + path + "\"/>\n";
        }
        svg += fmt("<rect x=\"%g\" y=\"%g\" width=\"12\" height=\"3\" ",
                   chart_width - margin_right + 12, legend_y - 4) +
               "fill=\"" + colour + "\"/>" +
               fmt("<text x=\"%g\" y=\"%g\">", chart_width - margin_right + 30, legend_y) +
               escape(s.label) + "</text>\n";
    }
    return svg + "</g>\n";
}

} // namespace

std::string render_svg(const std::vector<SvgChart>& charts) {
    std::string svg =
        fmt("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%g\" height=\"%g\" "
            "font-family=\"sans-serif\" font-size=\"12\">\n",
            chart_width, chart_height * double(std::max<std::size_t>(charts.size(), 1)));
    svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    for (std::size_t i = 0; i < charts.size(); ++i)
        svg += render_panel(charts[i], chart_height * double(i));
    return svg + "</svg>\n";
}

} // namespace vsl::analysis
