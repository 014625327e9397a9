#include "analysis/compare.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsl::analysis {

namespace {

/// The curve's finite rows, at least two distinct points of them.
Curve finite_rows(const Curve& c) {
    if (c.x.size() != c.y.size())
        throw std::invalid_argument(c.label + ": x and y have different lengths");
    Curve out{c.label, {}, {}};
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        if (std::isfinite(c.x[i]) && std::isfinite(c.y[i])) {
            out.x.push_back(c.x[i]);
            out.y.push_back(c.y[i]);
        }
    }
    bool distinct = false;
    for (std::size_t i = 1; i < out.x.size() && !distinct; ++i)
        distinct = out.x[i] != out.x[0] || out.y[i] != out.y[0];
    if (!distinct)
        throw std::invalid_argument(c.label + ": needs at least two distinct finite points");
    return out;
}

/// x non-decreasing along the curve, after reversing a decreasing one; false if x turns back.
bool make_increasing(Curve& c) {
    if (c.x.front() > c.x.back()) {
        std::reverse(c.x.begin(), c.x.end());
        std::reverse(c.y.begin(), c.y.end());
    }
    return c.x.front() < c.x.back() && std::is_sorted(c.x.begin(), c.x.end());
}

/// Points in the plane, each axis divided by its scale.
struct Path {
    std::vector<double> x, y;
};

Path scaled(const Curve& c, double sx, double sy) {
    Path p;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        p.x.push_back(c.x[i] / sx);
        p.y.push_back(c.y[i] / sy);
    }
    return p;
}

/// `n` points evenly spaced along the path's length (its vertices when it has no length).
Path along_length(const Path& p, std::size_t n) {
    std::vector<double> s(p.x.size(), 0.0);
    for (std::size_t i = 1; i < s.size(); ++i)
        s[i] = s[i - 1] + std::hypot(p.x[i] - p.x[i - 1], p.y[i] - p.y[i - 1]);
    if (s.back() == 0) return p;
    std::vector<double> at(n);
    for (std::size_t i = 0; i < n; ++i) at[i] = s.back() * double(i) / double(n - 1);
    return {resample(s, p.x, at), resample(s, p.y, at)};
}

/// Distance from (x, y) to the polyline p.
double distance_to(const Path& p, double x, double y) {
    double best = INFINITY;
    for (std::size_t i = 0; i + 1 < p.x.size(); ++i) {
        const double dx = p.x[i + 1] - p.x[i], dy = p.y[i + 1] - p.y[i];
        const double len2 = dx * dx + dy * dy;
        double t = len2 > 0 ? ((x - p.x[i]) * dx + (y - p.y[i]) * dy) / len2 : 0;
        t = std::clamp(t, 0.0, 1.0);
        best = std::min(best, std::hypot(x - (p.x[i] + t * dx), y - (p.y[i] + t * dy)));
    }
    return best;
}

Comparison compare_paths(const std::vector<Curve>& cs, std::size_t reference, std::size_t points) {
    const Curve& r = cs[reference];
    auto extent = [](const std::vector<double>& v) {
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        return *hi - *lo;
    };
    double sx = extent(r.x), sy = extent(r.y);
    // a reference flat on one axis: that axis is scaled like the other
    if (sx == 0) sx = sy;
    if (sy == 0) sy = sx;
    const Path ref = scaled(r, sx, sy);
    const Path ref_points = along_length(ref, points);
    const double ref_peak = *std::max_element(r.y.begin(), r.y.end());

    Comparison out;
    out.mode = CompareMode::path;
    out.reference = reference;
    for (const Curve& c : cs) {
        const Path p = scaled(c, sx, sy);
        const Path p_points = along_length(p, points);
        CurveMetrics m;
        double sum2 = 0;
        std::size_t n = 0;
        auto measure = [&](const Path& from, const Path& to) {
            for (std::size_t i = 0; i < from.x.size(); ++i, ++n) {
                const double d = distance_to(to, from.x[i], from.y[i]);
                sum2 += d * d;
                m.max_abs = std::max(m.max_abs, d);
            }
        };
        measure(p_points, ref);
        measure(ref_points, p);
        m.rms = std::sqrt(sum2 / double(n));
        const std::size_t peak = std::max_element(c.y.begin(), c.y.end()) - c.y.begin();
        m.peak_x = c.x[peak];
        m.peak_y = c.y[peak];
        m.error_at_peak = m.peak_y - ref_peak;
        out.metrics.push_back(m);
    }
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
    for (const Curve& c : curves) cs.push_back(finite_rows(c));
    bool functions = true;
    for (Curve& c : cs) functions = make_increasing(c) && functions;
    if (!functions) return compare_paths(cs, reference, points);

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

} // namespace vsl::analysis
