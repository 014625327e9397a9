// Initial-state targeting (section 4.1): the three-step generation's n_t and sigma_A that reach
// a wanted n0 (and z0 or zm0) at p0. The paper's operator "has to choose n_t in step 1 by
// estimating a priori the possible shift from n_t to n0"; here each round generates the
// current guess and a neighbour (a second neighbour in sigma_A when a connectivity is wanted),
// each over `draws` seeds, and the next guess solves the local linear model n0(n_t, sigma_A)
// (and z(n_t, sigma_A)) fitted by least squares to the points nearest the target: a secant
// method on a monotone map whose regression over all nearby points averages the seeds' noise.
#include "jobs/adaptive_campaign.hpp"
#include "jobs/spec.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace vsl::jobs {

namespace {

using nlohmann::json;

struct Target {
    double n0 = 0, n0_tol = 0.003;
    std::string z_key; ///< "", "z0" or "zm0"
    double z = 0, z_tol = 0.1;
};

struct Point {
    double nt = 0, adhesion_kPa = 0;
    int round = 0, probe = 0;
    std::vector<double> n0, z;
    std::vector<std::int64_t> job_ids;
    int failed = 0;
    double n0_mean() const { return mean(n0); }
    double z_mean() const { return mean(z); }
    static double mean(const std::vector<double>& v) {
        double s = 0;
        for (double x : v) s += x / double(v.size());
        return v.empty() ? NAN : s;
    }
};

struct Setup {
    json generate;
    Target target;
    long long draws = 2, max_rounds = 8;
    std::array<double, 2> nt_bounds{0.25, 0.6}, a_bounds{0, 20000};
    std::uint64_t seed = 1;
    std::string label;
};

std::array<double, 2> read_bounds(SpecReader& r, const std::string& key, std::array<double, 2> def,
                                  double lo, double hi) {
    const json& v = r.raw(key);
    if (v.is_null()) return def;
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
        !(v[0].get<double>() >= lo) || !(v[1].get<double>() <= hi) ||
        !(v[0].get<double>() < v[1].get<double>())) {
        r.problem(key, "must be [min, max] with " + range_text(lo, hi, false, false) +
                           " containing min < max");
        return def;
    }
    return {v[0].get<double>(), v[1].get<double>()};
}

Setup read_setup(const json& canonical) {
    Setup s;
    s.generate = canonical["generate"];
    const json& t = canonical["target"];
    s.target.n0 = t["n0"];
    s.target.n0_tol = t["n0_tolerance"];
    if (t.contains("z0") || t.contains("zm0")) {
        s.target.z_key = t.contains("z0") ? "z0" : "zm0";
        s.target.z = t[s.target.z_key];
        s.target.z_tol = t["z_tolerance"];
    }
    s.draws = canonical["draws"];
    s.max_rounds = canonical["max_rounds"];
    s.nt_bounds = canonical["bounds"]["target_porosity"];
    s.a_bounds = canonical["bounds"]["adhesion_kPa"];
    s.seed = s.generate.value("seed", std::uint64_t{1});
    s.label = canonical.value("name", std::string("sample target"));
    return s;
}

json probe_job(const Setup& s, double nt, double a, int round, int probe, long long draw) {
    json g = s.generate;
    g["kind"] = "generate";
    g["target_porosity"] = nt;
    g["adhesion_kPa"] = a;
    g["seed"] = s.seed + std::uint64_t(draw);
    g["name"] = s.label + ": round " + std::to_string(round) + ", probe " + std::to_string(probe) +
                ", draw " + std::to_string(draw);
    return g;
}

/// How far a point is from the target, in tolerances (the larger of n0's and z's).
double miss(const Setup& s, const Point& p) {
    if (p.n0.empty()) return INFINITY;
    double m = std::abs(p.n0_mean() - s.target.n0) / s.target.n0_tol;
    if (!s.target.z_key.empty())
        m = std::max(m, std::abs(p.z_mean() - s.target.z) / s.target.z_tol);
    return m;
}

/// Least squares y = c0 + c1 x1 + c2 x2 (Cramer's rule on the 3x3 normal equations); false
/// when the points do not span the plane.
bool fit_plane(const std::vector<std::array<double, 3>>& xy, std::array<double, 3>& c) {
    double m[3][3] = {}, v[3] = {};
    for (const auto& p : xy) {
        const double row[3] = {1, p[0], p[1]};
        for (int i = 0; i < 3; ++i) {
            v[i] += row[i] * p[2];
            for (int j = 0; j < 3; ++j) m[i][j] += row[i] * row[j];
        }
    }
    auto det3 = [](double a[3][3]) {
        return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
               a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
               a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    };
    const double d = det3(m);
    if (!(std::abs(d) > 1e-14)) return false;
    for (int k = 0; k < 3; ++k) {
        double mk[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) mk[i][j] = j == k ? v[i] : m[i][j];
        c[k] = det3(mk) / d;
    }
    return true;
}

/// The next guess from the points nearest the target (the secant step of the local linear model).
std::array<double, 2> predict(const Setup& s, std::vector<Point> pts, std::array<double, 2> c) {
    pts.erase(std::remove_if(pts.begin(), pts.end(), [](const Point& p) { return p.n0.empty(); }),
              pts.end());
    if (pts.empty()) return c;
    std::sort(pts.begin(), pts.end(),
              [&](const Point& a, const Point& b) { return miss(s, a) < miss(s, b); });
    const Point& best = pts.front();
    double nt = best.nt, a = best.adhesion_kPa;
    const std::size_t use = std::min<std::size_t>(pts.size(), s.target.z_key.empty() ? 4 : 6);
    std::vector<double> x, y;
    std::vector<std::array<double, 3>> pn, pz;
    for (std::size_t i = 0; i < use; ++i) {
        x.push_back(pts[i].nt);
        y.push_back(pts[i].n0_mean());
        pn.push_back({pts[i].nt, pts[i].adhesion_kPa, pts[i].n0_mean()});
        pz.push_back({pts[i].nt, pts[i].adhesion_kPa, pts[i].z_mean()});
    }
    std::array<double, 3> cn{}, cz{};
    const double a_scale = std::max(1.0, s.a_bounds[1] - s.a_bounds[0]);
    if (!s.target.z_key.empty() && fit_plane(pn, cn) && fit_plane(pz, cz)) {
        // n0* = cn0 + cn1 nt + cn2 A and z* = cz0 + cz1 nt + cz2 A, solved for (nt, A)
        const double det = cn[1] * cz[2] - cn[2] * cz[1];
        if (std::abs(det) * a_scale > 1e-9) {
            const double rn = s.target.n0 - cn[0], rz = s.target.z - cz[0];
            nt = (rn * cz[2] - cn[2] * rz) / det;
            a = (cn[1] * rz - rn * cz[1]) / det;
        }
    } else {
        // A monotone map: a slope below 0.1 is noise, and n0 then follows n_t with a shift.
        const auto fit = fit_line(x, y);
        const double slope = fit && fit->slope > 0.1 ? fit->slope : 1.0;
        nt = best.nt + (s.target.n0 - best.n0_mean()) / slope;
    }
    // Steps limited to what the local model can be trusted for.
    nt = std::clamp(nt, best.nt - 0.03, best.nt + 0.03);
    a = std::clamp(a, best.adhesion_kPa - 0.3 * a_scale, best.adhesion_kPa + 0.3 * a_scale);
    return {std::clamp(nt, s.nt_bounds[0], s.nt_bounds[1]),
            std::clamp(a, s.a_bounds[0], s.a_bounds[1])};
}

/// The round's probes: the guess and a neighbour in n_t (toward the last step), and one in
/// sigma_A when a connectivity is wanted, inside the bounds.
std::vector<std::array<double, 2>> probes_of(const Setup& s, std::array<double, 2> c, double dir) {
    auto inside = [](double x, double h, const std::array<double, 2>& b) {
        return x + h <= b[1] && x + h >= b[0] ? x + h : x - h;
    };
    std::vector<std::array<double, 2>> out = {c, {inside(c[0], 0.005 * dir, s.nt_bounds), c[1]}};
    if (!s.target.z_key.empty())
        out.push_back({c[0], inside(c[1], 0.1 * (s.a_bounds[1] - s.a_bounds[0]), s.a_bounds)});
    return out;
}

json point_json(const Setup& s, const Point& p) {
    auto stdev = [](const std::vector<double>& v) {
        if (v.size() < 2) return 0.0;
        const double m = Point::mean(v);
        double ss = 0;
        for (double x : v) ss += (x - m) * (x - m);
        return std::sqrt(ss / double(v.size() - 1));
    };
    json j = {{"round", p.round},        {"probe", p.probe},
              {"target_porosity", p.nt}, {"adhesion_kPa", p.adhesion_kPa},
              {"n0_draws", p.n0},        {"n0_mean", nullptr},
              {"n0_std", stdev(p.n0)},   {"failed", p.failed},
              {"jobs", p.job_ids},       {"miss_in_tolerances", nullptr}};
    if (!p.n0.empty()) {
        j["n0_mean"] = p.n0_mean();
        j["miss_in_tolerances"] = miss(s, p);
    }
    if (!s.target.z_key.empty()) {
        j[s.target.z_key + "_draws"] = p.z;
        j[s.target.z_key + "_mean"] = p.z.empty() ? json(nullptr) : json(p.z_mean());
    }
    return j;
}

json report_of(const Setup& s, const std::vector<Point>& pts, bool finished) {
    json points = json::array(), rows = json::array();
    const Point* best = nullptr;
    for (const Point& p : pts) {
        points.push_back(point_json(s, p));
        if (!p.n0.empty() && (!best || miss(s, p) < miss(s, *best))) best = &p;
        const json& j = points.back();
        rows.push_back({p.round, p.probe, p.nt, p.adhesion_kPa, j["n0_mean"], j["n0_std"],
                        s.target.z_key.empty() ? json(nullptr) : j[s.target.z_key + "_mean"],
                        p.n0.size(), p.failed});
    }
    json target = {{"n0", s.target.n0}, {"n0_tolerance", s.target.n0_tol}, {"draws", s.draws}};
    if (!s.target.z_key.empty()) {
        target[s.target.z_key] = s.target.z;
        target["z_tolerance"] = s.target.z_tol;
    }
    const bool reached = best && miss(s, *best) <= 1.0;
    json report = {{"target", target},
                   {"reached", reached},
                   {"finished", finished},
                   {"best", best ? point_json(s, *best) : json(nullptr)},
                   {"points", points}};
    if (finished && !reached)
        report["note"] = "not reached in " + std::to_string(s.max_rounds) +
                         " rounds (the bounds, or the seeds' scatter against the tolerance)";
    return {{"sample_target", report},
            {"table",
             {{"columns",
               {"round", "probe", "target_porosity", "adhesion_kPa", "n0_mean", "n0_std",
                s.target.z_key.empty() ? std::string("z") : s.target.z_key + "_mean", "draws_done",
                "draws_failed"}},
              {"rows", rows}}}};
}

} // namespace

void plan_sample_target(SpecReader& r, CampaignPlan& plan, std::vector<Problem>& problems) {
    const json& gen = r.raw("generate");
    if (!gen.is_object()) {
        r.problem("generate", "must be a generation spec (spheres, p0_kPa, target_porosity as "
                              "the first guess, adhesion_kPa, ...)");
        for (const char* k : {"target", "draws", "max_rounds", "bounds"}) r.raw(k);
        return;
    }
    SpecReader t = r.object("target");
    json target = {{"n0", t.required_number("n0", 0, 1, true, true)},
                   {"n0_tolerance", t.number("n0_tolerance", 0.003, 0, 0.1, true)}};
    if (t.has("z0") && t.has("zm0")) t.problem("z0", "give z0 or zm0, not both");
    for (const char* key : {"z0", "zm0"})
        if (t.has(key)) {
            target[key] = t.required_number(key, 0, 12, true);
            target["z_tolerance"] = t.number("z_tolerance", 0.1, 0, 12, true);
        }
    if (!target.contains("z_tolerance") && t.has("z_tolerance"))
        t.problem("z_tolerance", "needs a connectivity target (z0 or zm0)");
    t.finish();
    const long long draws = r.integer("draws", 2, 1, 20);
    const long long max_rounds = r.integer("max_rounds", 8, 1, 50);
    SpecReader b = r.object("bounds");
    const double cloud = gen.value("cloud_porosity", 0.7);
    const auto ntb = read_bounds(b, "target_porosity", {0.25, std::min(0.6, cloud - 0.01)}, 0, 1);
    const auto ab = read_bounds(b, "adhesion_kPa", {0, 20000}, 0, 1e9);
    b.finish();
    const double nt0 = gen.value("target_porosity", 0.37), a0 = gen.value("adhesion_kPa", 0.0);
    if (gen.contains("target_porosity") && (nt0 < ntb[0] || nt0 > ntb[1]))
        r.problem("generate.target_porosity", "the first guess must lie in bounds.target_porosity");
    if (a0 < ab[0] || a0 > ab[1])
        r.problem("generate.adhesion_kPa", "must lie in bounds.adhesion_kPa");
    if (!problems.empty()) return;
    plan.canonical["generate"] = gen;
    plan.canonical["generate"]["target_porosity"] = nt0;
    plan.canonical["generate"]["adhesion_kPa"] = a0;
    plan.canonical["target"] = target;
    plan.canonical["draws"] = draws;
    plan.canonical["max_rounds"] = max_rounds;
    plan.canonical["bounds"] = {{"target_porosity", ntb}, {"adhesion_kPa", ab}};
    // Every probe is this generation with n_t, sigma_A and the seed changed.
    check_campaign_job(probe_job(read_setup(plan.canonical), nt0, a0, 0, 0, 0), "generate.",
                       problems);
    if (problems.empty()) plan.jobs = replay_sample_target(plan, {}).next;
}

AdaptiveState replay_sample_target(const CampaignPlan& plan, const std::vector<CampaignRun>& runs) {
    const Setup s = read_setup(plan.canonical);
    AdaptiveState out;
    std::vector<Point> pts;
    std::array<double, 2> c = {s.generate["target_porosity"].get<double>(),
                               s.generate["adhesion_kPa"].get<double>()};
    double dir = 1;
    std::size_t offset = 0;
    for (int round = 0; round < s.max_rounds; ++round) {
        const auto probes = probes_of(s, c, dir);
        std::vector<PlannedJob> batch;
        for (std::size_t p = 0; p < probes.size(); ++p)
            for (long long d = 0; d < s.draws; ++d)
                batch.push_back({probe_job(s, probes[p][0], probes[p][1], round, int(p), d),
                                 std::nullopt,
                                 {{"round", round},
                                  {"probe", p},
                                  {"draw", d},
                                  {"target_porosity", probes[p][0]},
                                  {"adhesion_kPa", probes[p][1]}}});
        if (runs.size() == offset) {
            out.next = std::move(batch);
            break;
        }
        if (runs.size() < offset + batch.size()) {
            out.problem = "the store holds part of round " + std::to_string(round);
            break;
        }
        if (take_stored_batch(out, runs, offset, batch)) break;
        for (std::size_t p = 0; p < probes.size(); ++p) {
            Point pt;
            pt.nt = probes[p][0];
            pt.adhesion_kPa = probes[p][1];
            pt.round = round;
            pt.probe = int(p);
            for (long long d = 0; d < s.draws; ++d) {
                const CampaignRun& run = runs[offset + p * std::size_t(s.draws) + std::size_t(d)];
                pt.job_ids.push_back(run.job_id);
                if (run.state == "done" && run.summary.contains("n0")) {
                    pt.n0.push_back(run.summary["n0"]);
                    if (!s.target.z_key.empty()) pt.z.push_back(run.summary[s.target.z_key]);
                } else {
                    ++pt.failed;
                }
            }
            pts.push_back(std::move(pt));
        }
        offset += batch.size();
        const bool reached = std::any_of(pts.end() - long(probes.size()), pts.end(),
                                         [&](const Point& p) { return miss(s, p) <= 1.0; });
        const auto next = predict(s, pts, c);
        dir = next[0] >= c[0] ? 1 : -1;
        c = next;
        if (reached || round + 1 == s.max_rounds) out.finished = true;
        if (reached) break;
    }
    if (offset < runs.size() && out.finished)
        out.problem = "the store holds jobs beyond the search's end";
    out.report = report_of(s, pts, out.finished);
    return out;
}

} // namespace vsl::jobs
