#include "service/compare.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsl::service {

namespace {

/// The curve's finite rows with x made non-decreasing (a decreasing curve is reversed).
Curve cleaned(const Curve& c) {
    if (c.x.size() != c.y.size())
        throw std::invalid_argument(c.label + ": x and y have different lengths");
    Curve out{c.label, {}, {}};
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        if (std::isfinite(c.x[i]) && std::isfinite(c.y[i])) {
            out.x.push_back(c.x[i]);
            out.y.push_back(c.y[i]);
        }
    }
    if (out.x.size() < 2 || out.x.front() == out.x.back())
        throw std::invalid_argument(c.label + ": needs at least two distinct finite x values");
    if (out.x.front() > out.x.back()) {
        std::reverse(out.x.begin(), out.x.end());
        std::reverse(out.y.begin(), out.y.end());
    }
    if (!std::is_sorted(out.x.begin(), out.x.end()))
        throw std::invalid_argument(c.label +
                                    ": x is not monotonic along the curve, so y(x) is not "
                                    "defined; compare against another x column");
    return out;
}

} // namespace

std::vector<double> resample(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& at) {
    std::vector<double> out;
    out.reserve(at.size());
    for (double a : at) {
        if (a <= x.front()) {
            out.push_back(y.front());
            continue;
        }
        if (a >= x.back()) {
            out.push_back(y.back());
            continue;
        }
        // first x > a; the segment [k-1, k] brackets a (x[k-1] <= a < x[k])
        const std::size_t k = std::upper_bound(x.begin(), x.end(), a) - x.begin();
        const double x0 = x[k - 1], x1 = x[k];
        const double t = (a - x0) / (x1 - x0);
        out.push_back(y[k - 1] + t * (y[k] - y[k - 1]));
    }
    return out;
}

Comparison compare_curves(const std::vector<Curve>& curves, std::size_t reference,
                          std::size_t points) {
    if (curves.empty()) throw std::invalid_argument("no curves to compare");
    if (reference >= curves.size()) throw std::invalid_argument("reference curve out of range");
    if (points < 2) throw std::invalid_argument("points must be at least 2");
    std::vector<Curve> cs;
    cs.reserve(curves.size());
    for (const Curve& c : curves) cs.push_back(cleaned(c));

    double lo = -INFINITY, hi = INFINITY;
    for (const Curve& c : cs) {
        lo = std::max(lo, c.x.front());
        hi = std::min(hi, c.x.back());
    }
    if (!(lo < hi)) throw std::invalid_argument("the curves share no x range");

    Comparison out;
    out.reference = reference;
    out.grid.resize(points);
    for (std::size_t i = 0; i < points; ++i)
        out.grid[i] = i + 1 == points ? hi : lo + (hi - lo) * double(i) / double(points - 1);
    for (const Curve& c : cs) out.y.push_back(resample(c.x, c.y, out.grid));

    const std::vector<double>& yr = out.y[reference];
    const std::size_t ref_peak = std::max_element(yr.begin(), yr.end()) - yr.begin();
    for (const std::vector<double>& y : out.y) {
        CurveMetrics m;
        double sum2 = 0;
        for (std::size_t i = 0; i < points; ++i) {
            const double d = y[i] - yr[i];
            sum2 += d * d;
            m.max_abs = std::max(m.max_abs, std::abs(d));
        }
        m.rms = std::sqrt(sum2 / double(points));
        m.error_at_peak = y[ref_peak] - yr[ref_peak];
        const std::size_t peak = std::max_element(y.begin(), y.end()) - y.begin();
        m.peak_x = out.grid[peak];
        m.peak_y = y[peak];
        out.metrics.push_back(m);
    }
    return out;
}

} // namespace vsl::service
