#include "regress/regress_compare.hpp"

#include "analysis/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vsl::regress {

using namespace vsl::analysis; // resampled curves and their metrics

namespace {

using nlohmann::json;

void flatten_into(const json& j, const std::string& prefix, std::map<std::string, json>& out) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            flatten_into(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    } else if (!j.is_array() && !prefix.empty()) {
        out[prefix] = j;
    }
}

const jobs::Series* find_series(const jobs::JobOutput& out, const std::string& name) {
    for (const auto& s : out.series)
        if (s.name == name) return &s;
    return nullptr;
}

/// x and y of a series' finite rows, x checked non-decreasing so that y(x) is a function.
/// Returns an empty curve and sets `why` when it cannot be had.
Curve series_curve(const jobs::JobOutput& out, const std::string& series, const std::string& x,
                   const std::string& y, std::string& why) {
    const jobs::Series* s = find_series(out, series);
    Curve c{series + ":" + y + "(" + x + ")", {}, {}};
    if (!s) {
        why = "the job has no series '" + series + "'";
        return c;
    }
    for (const auto& col : {x, y})
        if (std::find(s->columns.begin(), s->columns.end(), col) == s->columns.end()) {
            why = "series '" + series + "' has no column '" + col + "'";
            return c;
        }
    const auto& xs = s->column(x);
    const auto& ys = s->column(y);
    for (std::size_t i = 0; i < xs.size(); ++i)
        if (std::isfinite(xs[i]) && std::isfinite(ys[i])) {
            c.x.push_back(xs[i]);
            c.y.push_back(ys[i]);
        }
    if (c.x.size() < 2 || c.x.front() >= c.x.back() || !std::is_sorted(c.x.begin(), c.x.end())) {
        why = "'" + x + "' does not increase along series '" + series +
              "', so the curve is not a function of it; choose another x";
        c.x.clear();
        c.y.clear();
    }
    return c;
}

std::string point_label(const CurveEntry& c, double at) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g", at);
    return c.series + ":" + c.y + "(" + c.x + "=" + buf + ")";
}

Check check_value(const std::string& key, const SummaryEntry& e, const json* now) {
    Check c;
    c.quantity = key;
    c.baseline = e.value;
    if (!now) {
        c.in_now = false;
        c.pass = false;
        c.note = "no longer in the summary";
        return c;
    }
    c.now = *now;
    if (e.value.is_number() && now->is_number()) {
        const double b = e.value.get<double>(), n = now->get<double>();
        c.diff = n - b;
        c.allowed = e.tolerance.allowed(b, 0);
        c.pass = std::abs(n - b) <= *c.allowed;
        return c;
    }
    c.pass = e.value == *now;
    if (!c.pass) c.note = "changed";
    return c;
}

void check_curve(const CurveEntry& e, const jobs::JobOutput& now, std::vector<Check>& out) {
    std::string why;
    const Curve c = series_curve(now, e.series, e.x, e.y, why);
    if (c.x.empty()) {
        Check k;
        k.quantity = e.series + ":" + e.y + "(" + e.x + ")";
        k.pass = false;
        k.note = why;
        out.push_back(k);
        return;
    }
    const auto [lo, hi] = std::minmax_element(e.values.begin(), e.values.end());
    const double range = e.values.empty() ? 0 : *hi - *lo;
    // Beyond the end of a shorter run the curve holds its last value (resample clamps): a run
    // that stops early then differs by how far the baseline moved after that point.
    const std::vector<double> y = resample(c.x, c.y, e.at);
    for (std::size_t i = 0; i < e.at.size(); ++i) {
        Check k;
        k.quantity = point_label(e, e.at[i]);
        k.baseline = e.values[i];
        k.now = y[i];
        k.diff = y[i] - e.values[i];
        k.allowed = e.tolerance.allowed(e.values[i], range);
        k.pass = std::abs(*k.diff) <= *k.allowed;
        out.push_back(k);
    }
}

} // namespace

std::map<std::string, json> flatten(const json& summary) {
    std::map<std::string, json> out;
    flatten_into(summary, "", out);
    return out;
}

std::vector<Check> compare(const Baseline& expected, const jobs::JobOutput& now,
                           const Rules& rules) {
    std::vector<Check> checks;
    const auto values = flatten(now.summary);
    for (const auto& [key, e] : expected.summary) {
        auto it = values.find(key);
        checks.push_back(check_value(key, e, it == values.end() ? nullptr : &it->second));
    }
    for (const auto& [key, v] : values) {
        if (expected.summary.count(key)) continue;
        const SummaryRule* r = rule_for(rules, expected.kind, key);
        if (!r || r->ignore) continue;
        Check c;
        c.quantity = key;
        c.now = v;
        c.in_baseline = false;
        c.pass = false;
        c.note = "not in the baseline";
        checks.push_back(c);
    }
    for (const auto& curve : expected.curves) check_curve(curve, now, checks);
    return checks;
}

Baseline make_baseline(const std::string& kind, const jobs::JobOutput& out, const Rules& rules,
                       const Baseline* previous) {
    Baseline b;
    b.kind = kind;
    for (const auto& [key, v] : flatten(out.summary)) {
        const SummaryRule* r = rule_for(rules, kind, key);
        if (!r || r->ignore) continue;
        SummaryEntry e{v, r->tolerance};
        if (previous && previous->summary.count(key))
            e.tolerance = previous->summary.at(key).tolerance;
        b.summary[key] = e;
    }
    // The curves of the previous baseline as they were chosen, else the rules' for this kind.
    std::vector<CurveRule> wanted;
    if (previous && !previous->curves.empty()) {
        for (const auto& c : previous->curves)
            wanted.push_back({c.series, c.x, {c.y}, static_cast<int>(c.at.size()), c.tolerance});
    } else if (rules.curves.count(kind)) {
        wanted = rules.curves.at(kind);
    }
    for (const auto& w : wanted) {
        for (const auto& y : w.y) {
            std::string why;
            const Curve c = series_curve(out, w.series, w.x, y, why);
            if (c.x.empty())
                throw SuiteError("curve " + w.series + ":" + y + "(" + w.x + "): " + why);
            const Comparison grid = compare_curves({c}, 0, static_cast<std::size_t>(w.points));
            b.curves.push_back({w.series, w.x, y, w.tolerance, grid.grid, grid.y[0]});
        }
    }
    return b;
}

} // namespace vsl::regress
