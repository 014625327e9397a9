#include "regress/regress_suite.hpp"

#include "jobs/spec.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace vsl::regress {

namespace {

using jobs::Problem;
using jobs::SpecReader;
using nlohmann::json;
namespace fs = std::filesystem;

constexpr double big = 1e300;

/// One SuiteError for every problem of a file: "FILE: field: message" a line each.
[[noreturn]] void fail(const fs::path& file, const std::vector<Problem>& problems) {
    std::string msg = file.string() + ":";
    if (problems.size() == 1) {
        const Problem& p = problems.front();
        msg += " " + (p.field.empty() ? "" : p.field + ": ") + p.message;
    } else {
        msg += " " + std::to_string(problems.size()) + " problems";
        for (const auto& p : problems)
            msg += "\n  " + (p.field.empty() ? "(file)" : p.field) + ": " + p.message;
    }
    throw SuiteError(msg);
}

json read_json_file(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw SuiteError("cannot read " + file.string());
    std::ostringstream s;
    s << in.rdbuf();
    try {
        return json::parse(s.str());
    } catch (const json::parse_error& e) {
        throw SuiteError(file.string() + ": not JSON: " + e.what());
    }
}

Tolerance read_tolerance(SpecReader& r) {
    Tolerance t;
    t.abs = r.number("abs", 0, 0, big);
    t.rel = r.number("rel", 0, 0, big);
    t.rel_range = r.number("rel_range", 0, 0, big);
    return t;
}

void write_tolerance(nlohmann::ordered_json& j, const Tolerance& t) {
    if (t.abs > 0) j["abs"] = t.abs;
    if (t.rel > 0) j["rel"] = t.rel;
    if (t.rel_range > 0) j["rel_range"] = t.rel_range;
}

std::string required_string(SpecReader& r, const std::string& key) {
    if (!r.has(key)) {
        r.raw(key);
        r.problem(key, "is required: a string");
        return {};
    }
    return r.optional_string(key).value_or("");
}

std::vector<std::string> string_list(SpecReader& r, const std::string& key) {
    const json& v = r.raw(key);
    std::vector<std::string> out;
    if (v.is_string()) return {v.get<std::string>()};
    if (!v.is_array() || v.empty()) {
        r.problem(key, "is required: a column name or a non-empty list of them");
        return out;
    }
    for (std::size_t k = 0; k < v.size(); ++k) {
        if (!v[k].is_string())
            r.problem(key + "[" + std::to_string(k) + "]", "must be a column name");
        else
            out.push_back(v[k].get<std::string>());
    }
    return out;
}

std::vector<double> number_list(SpecReader& r, const std::string& key) {
    const json& v = r.raw(key);
    std::vector<double> out;
    if (!v.is_array()) {
        r.problem(key, "is required: a list of numbers");
        return out;
    }
    for (std::size_t k = 0; k < v.size(); ++k) {
        if (!v[k].is_number())
            r.problem(key + "[" + std::to_string(k) + "]", "must be a number");
        else
            out.push_back(v[k].get<double>());
    }
    return out;
}

SummaryRule read_summary_rule(SpecReader r) {
    SummaryRule s;
    s.match = required_string(r, "match");
    s.ignore = r.boolean("ignore", false);
    s.tolerance = read_tolerance(r);
    if (r.has("kind")) {
        std::vector<std::string> kinds = jobs::job_kinds();
        s.kind = r.choice("kind", "", kinds);
    }
    r.finish();
    return s;
}

CurveRule read_curve_rule(SpecReader r) {
    CurveRule c;
    c.series = r.optional_string("series").value_or(c.series);
    c.x = required_string(r, "x");
    c.y = string_list(r, "y");
    c.points = static_cast<int>(r.integer("points", c.points, 2, 100000));
    c.tolerance = read_tolerance(r);
    r.finish();
    return c;
}

/// A list of objects at `key`, each read by `read` with its own indexed path.
template <class T, class Read>
std::vector<T> object_list(SpecReader& r, const std::string& key, Read read,
                           std::vector<Problem>& out) {
    const json& v = r.raw(key);
    std::vector<T> items;
    if (v.is_null()) return items;
    if (!v.is_array()) {
        r.problem(key, "must be a list of objects");
        return items;
    }
    for (std::size_t k = 0; k < v.size(); ++k)
        items.push_back(read(SpecReader(v[k], r.field(key) + "[" + std::to_string(k) + "]", out)));
    return items;
}

SummaryEntry read_summary_entry(SpecReader r) {
    SummaryEntry e;
    if (!r.has("value")) r.problem("value", "is required: the expected value");
    e.value = r.raw("value");
    if (e.value.is_object() || e.value.is_array())
        r.problem("value", "must be a number, true/false, a string or null");
    e.tolerance = read_tolerance(r);
    r.finish();
    return e;
}

CurveEntry read_curve_entry(SpecReader r) {
    CurveEntry c;
    c.series = required_string(r, "series");
    c.x = required_string(r, "x");
    c.y = required_string(r, "y");
    c.tolerance = read_tolerance(r);
    c.at = number_list(r, "at");
    c.values = number_list(r, "values");
    if (c.at.size() != c.values.size())
        r.problem("values", "must have as many entries as 'at' (" + std::to_string(c.at.size()) +
                                "), has " + std::to_string(c.values.size()));
    r.finish();
    return c;
}

/// Replaces "sample": {"packing_file": PATH, ...} by the packing's text, PATH relative to the
/// suite folder: test scenes share one fixed packing instead of each generating its own, whose
/// generation is chaotic (see default_rules).
void inline_packing_file(json& spec, const fs::path& dir, std::vector<Problem>& problems) {
    if (!spec.is_object() || !spec.contains("sample") || !spec["sample"].is_object()) return;
    json& sample = spec["sample"];
    if (!sample.contains("packing_file")) return;
    if (sample.contains("packing")) {
        problems.push_back({"sample.packing_file", "give packing or packing_file, not both"});
        return;
    }
    const json& name = sample["packing_file"];
    if (!name.is_string()) {
        problems.push_back({"sample.packing_file", "must be a file name (relative to the suite)"});
        return;
    }
    const fs::path file = dir / name.get<std::string>();
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        problems.push_back({"sample.packing_file", "cannot read " + file.string()});
        return;
    }
    std::ostringstream text;
    text << in.rdbuf();
    sample.erase("packing_file");
    sample["packing"] = text.str();
}

/// The spec's problems for a suite scene: a valid job spec whose sample is inline, since
/// `vsl regress` runs without a database.
std::vector<Problem> scene_problems(const json& spec) {
    std::vector<Problem> problems = jobs::validate_spec(spec);
    if (spec.is_object() && spec.contains("sample") && spec["sample"].is_object() &&
        spec["sample"].contains("id"))
        problems.push_back({"sample.id", "a suite runs without a database: give the sample "
                                         "inline: generate, packing or packing_file"});
    return problems;
}

} // namespace

double Tolerance::allowed(double baseline, double range) const {
    return std::max({abs, rel * std::abs(baseline), rel_range * range});
}

bool glob_match(const std::string& pattern, const std::string& text) {
    // Iterative wildcard match with one backtrack point: '*' retries one character further.
    std::size_t p = 0, t = 0, star = std::string::npos, resume = 0;
    while (t < text.size()) {
        if (p < pattern.size() && pattern[p] == '*') {
            star = p++;
            resume = t;
        } else if (p < pattern.size() && pattern[p] == text[t]) {
            ++p;
            ++t;
        } else if (star != std::string::npos) {
            p = star + 1;
            t = ++resume;
        } else {
            return false;
        }
    }
    while (p < pattern.size() && pattern[p] == '*') ++p;
    return p == pattern.size();
}

const SummaryRule* rule_for(const Rules& rules, const std::string& kind, const std::string& key) {
    for (const auto& r : rules.summary)
        if ((r.kind.empty() || r.kind == kind) && glob_match(r.match, key)) return &r;
    return nullptr;
}

Rules default_rules() {
    // Chosen from measurements on the project's suite (README, "Regression suites"; redo them
    // with regress/sensitivity.py): a rounding-level change of a contact parameter (1e-12,
    // standing in for another compiler or CPU; DEM is chaotic, so such changes grow) moves no
    // compared value of the test scenes beyond a third of these, while a 5 % change of Ec, mu or
    // alpha_r moves some beyond them.
    Rules r;
    auto ignore = [&](const char* m, const char* kind = "") {
        r.summary.push_back({m, true, {}, kind});
    };
    auto tol = [&](const char* m, double abs, double rel, const char* kind = "") {
        r.summary.push_back({m, false, {abs, rel, 0}, kind});
    };
    // Servo and equilibrium quality: below their thresholds they are noise.
    ignore("*unbalanced");
    ignore("max_*");
    ignore("*energy.*");
    // Step counts of stages that end at a criterion (equilibrium) vary with every rounding.
    ignore("*steps");
    // Echoes of the spec, not results.
    ignore("*seed");
    ignore("*spheres");
    ignore("*target_porosity");
    ignore("*adhesion_kPa");
    ignore("*p0_kPa");
    ignore("*source");
    // The network's make-up (rattler and single-contact fractions, strong contacts, fabric
    // anisotropy) is as chaotic as the coordination numbers.
    tol("*microstructure.*", 0.02, 0.25);
    // Generation (growth, adhesion, consolidation from a cloud) is chaotic: at 300 spheres a
    // 1e-12 change moves coordination numbers by about 8 % and porosity by about 0.4 %.
    tol("*z0", 0, 0.25, "generate");
    tol("step*.z", 0, 0.25, "generate");
    tol("*zm0", 0, 0.1, "generate");
    tol("step*_kPa", 0, 0.2, "generate");
    tol("*", 1e-9, 0.012, "generate");
    // The undrained peak of a loose sample is flat: where along it the largest q falls jumps
    // with every rounding (a 1e-12 change of alpha_r or mu_min moved eps1 at the peak by 16
    // tolerances, and p there with it), while the peak value and the curve stay.
    ignore("*at_q_peak*", "undrained");
    // dt and the loading rate are functions of the parameters and the radii, not of the chaos.
    tol("dt", 0, 1e-6);
    tol("reference_strain_rate", 0, 1e-6);
    tol("*eps*", 2e-4, 0);
    tol("*gamma*", 2e-4, 0); // a program's shear strains, as the normal ones
    // r_u of a drained program stage is a held stress's noise (s11 of a simple shear)
    tol("stages.*.ru*", 0.01, 0, "program");
    // A stage ends at the first chunk past its condition: its duration jitters by a chunk.
    tol("stages.*.time_s", 0, 0.01, "program");
    tol("*_kPa", 0.5, 0.02);
    tol("*cycle*", 0, 0);
    tol("N_liq", 0, 0);
    tol("*", 1e-9, 0.005);

    auto curve = [&](const char* kind, const char* series, const char* x,
                     std::vector<std::string> y, double rel_range) {
        r.curves[kind].push_back({series, x, std::move(y), 20, {0, 0, rel_range}});
    };
    curve("drained", "main", "eps1", {"q_kPa", "eps_v"}, 0.01);
    // Static liquefaction is an instability: its curves are twice as noisy as the others.
    curve("undrained", "main", "eps1", {"q_kPa", "p_kPa"}, 0.02);
    // Its end comes when eps1 runs up to the cap, and when exactly jitters with every rounding.
    curve("q_constant", "main", "time", {"q_kPa", "p_kPa", "eps1", "eps_v"}, 0.03);
    curve("cyclic_undrained", "main", "time", {"q_kPa", "p_kPa", "eps1"}, 0.01);
    curve("cyclic_undrained", "cycles", "cycle", {"p_end_kPa"}, 0.01);
    curve("proportional", "main", "time", {"q_kPa", "eps_v"}, 0.01);
    curve("circular", "main", "time", {"eps1", "eps2", "eps_v"}, 0.01);
    // A program's held stresses (s11 of a simple shear) have a range of servo noise only, and
    // so no curve of their own: the shear stress, p' and the volume take the path's response.
    curve("program", "main", "time", {"s12_kPa", "p_kPa", "eps_v"}, 0.02);
    return r;
}

Rules read_rules(const json& j, const Rules& defaults, std::vector<Problem>& out) {
    SpecReader r(j, "", out);
    Rules rules = defaults;
    auto summary = object_list<SummaryRule>(r, "summary", read_summary_rule, out);
    rules.summary.insert(rules.summary.begin(), summary.begin(), summary.end());
    const json& curves = r.raw("curves");
    if (!curves.is_null() && !curves.is_object())
        r.problem("curves", "must be an object: job kind -> list of curves");
    if (curves.is_object()) {
        const auto kinds = jobs::job_kinds();
        SpecReader c(curves, "curves", out);
        for (auto it = curves.begin(); it != curves.end(); ++it) {
            if (std::find(kinds.begin(), kinds.end(), it.key()) == kinds.end()) {
                c.raw(it.key());
                c.problem(it.key(), "not a job kind");
                continue;
            }
            rules.curves[it.key()] = object_list<CurveRule>(c, it.key(), read_curve_rule, out);
        }
    }
    r.finish();
    return rules;
}

nlohmann::ordered_json to_json(const Baseline& b) {
    // ordered: the value first, then its tolerance, as a reader looks for them
    using ojson = nlohmann::ordered_json;
    ojson summary = ojson::object();
    for (const auto& [key, e] : b.summary) {
        ojson v = {{"value", e.value}};
        write_tolerance(v, e.tolerance);
        summary[key] = v;
    }
    ojson curves = ojson::array();
    for (const auto& c : b.curves) {
        ojson v = {{"series", c.series}, {"x", c.x}, {"y", c.y}};
        write_tolerance(v, c.tolerance);
        v["at"] = c.at;
        v["values"] = c.values;
        curves.push_back(v);
    }
    return {{"kind", b.kind}, {"summary", summary}, {"curves", curves}};
}

Baseline read_baseline(const json& j, std::vector<Problem>& out) {
    SpecReader r(j, "", out);
    Baseline b;
    b.kind = required_string(r, "kind");
    const json& summary = r.raw("summary");
    if (!summary.is_object()) r.problem("summary", "is required: an object of quantities");
    if (summary.is_object())
        for (auto it = summary.begin(); it != summary.end(); ++it)
            b.summary[it.key()] =
                read_summary_entry(SpecReader(it.value(), "summary." + it.key(), out));
    b.curves = object_list<CurveEntry>(r, "curves", read_curve_entry, out);
    r.finish();
    return b;
}

Suite load_suite(const fs::path& dir, const std::vector<std::string>& only) {
    if (!fs::is_directory(dir)) throw SuiteError("no suite folder " + dir.string());
    Suite suite;
    suite.dir = dir;
    suite.rules = default_rules();
    const fs::path tol_file = dir / "tolerances.json";
    if (fs::exists(tol_file)) {
        std::vector<Problem> problems;
        suite.rules = read_rules(read_json_file(tol_file), suite.rules, problems);
        if (!problems.empty()) fail(tol_file, problems);
    }
    for (const auto& entry : fs::directory_iterator(dir)) {
        const fs::path& f = entry.path();
        if (!entry.is_regular_file() || f.extension() != ".json" ||
            f.filename() == "tolerances.json")
            continue;
        Scene s;
        s.name = f.stem().string();
        s.spec_file = f;
        s.baseline_file = dir / "baselines" / f.filename();
        s.spec = read_json_file(f);
        std::vector<Problem> problems;
        inline_packing_file(s.spec, dir, problems);
        if (problems.empty()) problems = scene_problems(s.spec);
        if (!problems.empty()) fail(f, problems);
        s.kind = s.spec["kind"].get<std::string>();
        suite.scenes.push_back(std::move(s));
    }
    std::sort(suite.scenes.begin(), suite.scenes.end(),
              [](const Scene& a, const Scene& b) { return a.name < b.name; });
    if (!only.empty()) {
        std::vector<Scene> kept;
        for (const auto& name : only) {
            auto it = std::find_if(suite.scenes.begin(), suite.scenes.end(),
                                   [&](const Scene& s) { return s.name == name; });
            if (it == suite.scenes.end())
                throw SuiteError("--only: no scene '" + name + "' (no " +
                                 (dir / (name + ".json")).string() + ")");
            kept.push_back(*it);
        }
        suite.scenes = std::move(kept);
    }
    if (suite.scenes.empty())
        throw SuiteError(dir.string() +
                         ": no scenes (a scene is a job spec SCENE.json in the folder)");
    return suite;
}

Baseline load_baseline(const Scene& scene) {
    if (!fs::exists(scene.baseline_file))
        throw SuiteError("scene '" + scene.name + "' has no baseline " +
                         scene.baseline_file.string() + "; record one with `vsl regress " +
                         scene.spec_file.parent_path().string() + " --update`");
    std::vector<Problem> problems;
    Baseline b = read_baseline(read_json_file(scene.baseline_file), problems);
    if (problems.empty() && b.kind != scene.kind)
        problems.push_back({"kind", "is '" + b.kind + "' but the scene " +
                                        scene.spec_file.string() + " is a '" + scene.kind +
                                        "' job; rerun with --update"});
    if (!problems.empty()) fail(scene.baseline_file, problems);
    return b;
}

std::optional<Baseline> previous_baseline(const Scene& scene) {
    if (!fs::exists(scene.baseline_file)) return std::nullopt;
    std::vector<Problem> problems;
    Baseline b = read_baseline(read_json_file(scene.baseline_file), problems);
    if (!problems.empty()) fail(scene.baseline_file, problems);
    if (b.kind != scene.kind) return std::nullopt;
    return b;
}

void save_baseline(const Scene& scene, const Baseline& b) {
    fs::create_directories(scene.baseline_file.parent_path());
    const fs::path tmp = scene.baseline_file.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) throw SuiteError("cannot write " + tmp.string());
        // Pretty at the top levels, one line per entry: a changed value is a one-line diff.
        const auto j = to_json(b);
        out << "{\n  \"kind\": " << j["kind"].dump() << ",\n  \"summary\": {";
        bool first = true;
        for (auto it = j["summary"].begin(); it != j["summary"].end(); ++it) {
            out << (first ? "\n    " : ",\n    ") << nlohmann::ordered_json(it.key()).dump() << ": "
                << it.value().dump();
            first = false;
        }
        out << "\n  },\n  \"curves\": [";
        first = true;
        for (const auto& c : j["curves"]) {
            out << (first ? "\n    " : ",\n    ") << c.dump();
            first = false;
        }
        out << "\n  ]\n}\n";
        if (!out) throw SuiteError("cannot write " + tmp.string());
    }
    fs::rename(tmp, scene.baseline_file);
}

} // namespace vsl::regress
