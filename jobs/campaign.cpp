#include "jobs/campaign.hpp"

#include "common/enum_names.hpp"

#include "jobs/adaptive_campaign.hpp"
#include "jobs/spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

namespace vsl::jobs {

namespace {

using nlohmann::json;

/// The job a campaign job's sample comes from is not known before it is queued; validation
/// stands in any id (the service checks the real one).
constexpr std::int64_t placeholder_job = 1;

bool starts_with(const std::string& s, const std::string& prefix) {
    return s.compare(0, prefix.size(), prefix) == 0;
}

/// Validates one expanded job, reporting its problems under the campaign's field names.
template <class Rename>
void check_job(const json& spec, std::vector<Problem>& problems, std::set<std::string>& seen,
               Rename rename) {
    std::vector<Problem> own;
    parse_spec(spec, own);
    for (Problem& p : own) {
        p.field = rename(p.field);
        if (seen.insert(p.field + "\n" + p.message).second) problems.push_back(std::move(p));
    }
}

/// A list of distinct values read by `read_one` (which reports its own problems).
template <class T, class ReadOne>
std::vector<T> read_list(SpecReader& r, const std::string& key, std::size_t max, ReadOne read_one,
                         const json& item_schema) {
    std::vector<T> out;
    const json& v = r.raw(key, {{"type", "array"},
                                {"minItems", 1},
                                {"maxItems", max},
                                {"uniqueItems", true},
                                {"items", item_schema}});
    if (!v.is_array() || v.empty() || v.size() > max) {
        r.problem(key, "must be a list of 1 to " + std::to_string(max) + " values");
        return out;
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
        const std::string field = r.field(key) + "[" + std::to_string(i) + "]";
        if (auto x = read_one(v[i], field)) {
            if (std::find(out.begin(), out.end(), *x) != out.end())
                r.problem("", field + " repeats an earlier value");
            else
                out.push_back(*x);
        }
    }
    return out;
}

// ---- liquefaction curve ------------------------------------------------------------------

void plan_liquefaction(SpecReader& r, CampaignPlan& plan, std::vector<Problem>& problems) {
    const json& sample =
        r.raw("sample",
              {{"type", "object"},
               {"description", "{\"generate\": {...}} (a new sample per seed) or {\"id\": N}"}});
    const bool generated = sample.is_object() && sample.contains("generate");
    const bool stored = sample.is_object() && sample.contains("id");
    if (!sample.is_object() || sample.size() != 1 || (!generated && !stored)) {
        r.problem("sample", "must be {\"generate\": {...}} (a new sample per seed) or "
                            "{\"id\": N} (one stored sample)");
        return;
    }
    const json& test_in =
        r.raw("test", {{"type", "object"}, {"description", "cyclic_undrained fields"}});
    json test = test_in.is_null() ? json::object() : test_in;
    if (!test.is_object()) {
        r.problem("test", "must be an object of cyclic_undrained fields");
        return;
    }
    for (const char* reserved : {"kind", "sample", "q_cyc_kPa", "cyclic_stress_ratio", "name"})
        if (test.contains(reserved))
            r.problem(std::string("test.") + reserved,
                      "is set by the campaign (amplitudes, seeds, sample); remove it");
    const auto amplitudes = read_list<double>(
        r, "amplitudes", 100,
        [&](const json& a, const std::string& field) -> std::optional<double> {
            if (!a.is_number() || !(a.get<double>() > 0 && a.get<double>() <= 5)) {
                problems.push_back({field, "must be q_cyc / (2 p0) in (0, 5]"});
                return std::nullopt;
            }
            return a.get<double>();
        },
        {{"type", "number"}, {"minimum", 0}, {"exclusiveMinimum", true}, {"maximum", 5}});
    const long long max_cycles = r.integer("max_cycles", 100, 1, 1000000);
    std::vector<long long> seeds;
    if (generated) {
        const json& g = sample["generate"];
        const long long own_seed = g.is_object() ? g.value("seed", 1LL) : 1LL;
        if (r.has("seeds"))
            seeds = read_list<long long>(
                r, "seeds", 1000,
                [&](const json& s, const std::string& field) -> std::optional<long long> {
                    if (!s.is_number_integer() || s.get<long long>() < 0) {
                        problems.push_back({field, "must be an integer in [0, 2^62]"});
                        return std::nullopt;
                    }
                    return s.get<long long>();
                },
                {{"type", "integer"}, {"minimum", 0}});
        else
            seeds = {own_seed};
    } else if (r.has("seeds")) {
        r.raw("seeds");
        r.problem("seeds", "needs sample {\"generate\": ...}: a stored sample has one seed");
    }
    if (!problems.empty()) return;

    std::set<std::string> seen;
    const std::string label = plan.name.empty() ? "liquefaction curve" : plan.name;
    auto add_tests = [&](const json& sample_ref, std::optional<std::size_t> sample_of,
                         const json& seed) {
        for (double a : amplitudes) {
            json spec = test;
            spec["kind"] = "cyclic_undrained";
            spec["sample"] = sample_ref;
            spec["cyclic_stress_ratio"] = a;
            spec["max_cycles"] = max_cycles;
            spec["name"] = label + ": q_cyc/(2 p0) = " + json(a).dump() +
                           (seed.is_null() ? "" : ", seed " + seed.dump());
            check_job(spec, problems, seen, [](const std::string& f) {
                return f == "cyclic_stress_ratio" ? std::string("amplitudes")
                       : f == "max_cycles"        ? f
                                                  : "test." + f;
            });
            plan.jobs.push_back({spec, sample_of, {{"seed", seed}, {"amplitude", a}}});
        }
    };
    if (stored) {
        add_tests(sample, std::nullopt, nullptr);
    } else {
        for (long long seed : seeds) {
            json gen = sample["generate"];
            gen["kind"] = "generate";
            gen["seed"] = seed;
            gen["name"] = label + ": sample, seed " + std::to_string(seed);
            check_job(gen, problems, seen,
                      [](const std::string& f) { return "sample.generate." + f; });
            const std::size_t index = plan.jobs.size();
            plan.jobs.push_back({gen, std::nullopt, {{"seed", seed}, {"role", "sample"}}});
            add_tests({{"job", placeholder_job}}, index, seed);
        }
    }
    plan.canonical["sample"] = sample;
    plan.canonical["test"] = test;
    plan.canonical["amplitudes"] = amplitudes;
    plan.canonical["max_cycles"] = max_cycles;
    if (generated) plan.canonical["seeds"] = seeds;
}

// ---- sweep -------------------------------------------------------------------------------

/// Sets a dotted path ("contact.mu_max") in `spec`, creating objects on the way.
bool set_path(json& spec, const std::string& path, const json& value) {
    json* at = &spec;
    std::size_t begin = 0;
    while (true) {
        const std::size_t dot = path.find('.', begin);
        const std::string key = path.substr(begin, dot - begin);
        if (key.empty() || !at->is_object()) return false;
        if (dot == std::string::npos) {
            (*at)[key] = value;
            return true;
        }
        at = &(*at)[key];
        if (at->is_null()) *at = json::object();
        begin = dot + 1;
    }
}

void plan_sweep(SpecReader& r, CampaignPlan& plan, std::vector<Problem>& problems) {
    const json& base = r.raw("base", {{"type", "object"}, {"description", "a job spec"}});
    const json& rows = r.raw("rows", {{"type", "array"},
                                      {"minItems", 1},
                                      {"maxItems", max_campaign_jobs},
                                      {"items", {{"type", "object"}}}});
    if (!base.is_object()) r.problem("base", "must be a job spec (an object)");
    if (!rows.is_array() || rows.empty() || rows.size() > max_campaign_jobs)
        r.problem("rows", "must be a list of 1 to " + std::to_string(max_campaign_jobs) +
                              " objects of overrides, e.g. {\"contact.mu_max\": 0.5}");
    if (!problems.empty()) return;
    std::set<std::string> seen;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const std::string row_field = "rows[" + std::to_string(i) + "]";
        if (!rows[i].is_object()) {
            problems.push_back({row_field, "must be an object of overrides"});
            continue;
        }
        json spec = base;
        bool ok = true;
        for (auto it = rows[i].begin(); it != rows[i].end(); ++it) {
            if (it.key() == "kind" || !set_path(spec, it.key(), it.value())) {
                problems.push_back(
                    {row_field + "." + it.key(),
                     "must be a dotted path into the base spec's objects (not kind)"});
                ok = false;
            }
        }
        if (!ok) continue;
        const json& overrides = rows[i];
        check_job(spec, problems, seen, [&](const std::string& f) {
            for (auto it = overrides.begin(); it != overrides.end(); ++it)
                if (f == it.key() || starts_with(f, it.key() + ".")) return row_field + "." + f;
            return "base." + f;
        });
        plan.jobs.push_back({spec, std::nullopt, {{"row", i}, {"overrides", overrides}}});
    }
    plan.canonical["base"] = base;
    plan.canonical["rows"] = rows;
}

// ---- accuracy study ----------------------------------------------------------------------

void plan_accuracy(SpecReader& r, CampaignPlan& plan, std::vector<Problem>& problems) {
    const json& tests = r.raw(
        "tests",
        {{"type", "array"}, {"minItems", 1}, {"maxItems", 20}, {"items", {{"type", "object"}}}});
    const json& ladders = r.raw("ladders", {{"type", "object"}, {"minProperties", 1}});
    const json seeds_schema = {
        {"type", "array"}, {"maxItems", 20}, {"items", {{"type", "integer"}, {"minimum", 0}}}};
    const json seeds = r.has("seeds") ? r.raw("seeds", seeds_schema) : json::array({2, 3});
    const json paired = r.has("paired_seeds") ? r.raw("paired_seeds", seeds_schema) : json::array();
    if (!tests.is_array() || tests.empty() || tests.size() > 20)
        r.problem("tests", "must be a list of 1 to 20 {\"label\": ..., \"spec\": job spec}");
    if (!ladders.is_object() || ladders.empty())
        r.problem("ladders", "must map a dotted setting (e.g. numerics.inertial_number) to its "
                             "values from cheap to costly; the last is the reference");
    if (!seeds.is_array() || seeds.size() > 20)
        r.problem("seeds", "must be a list of up to 20 extra seeds for the scatter");
    if (!problems.empty()) return;
    for (auto it = ladders.begin(); it != ladders.end(); ++it)
        if (!it.value().is_array() || it.value().size() < 2)
            r.problem("ladders." + it.key(), "must list at least two values, cheap to costly");
    for (std::size_t i = 0; i < seeds.size(); ++i)
        if (!seeds[i].is_number_integer() || seeds[i].get<long long>() < 0)
            r.problem("seeds[" + std::to_string(i) + "]", "must be an integer in [0, 2^62]");
    // A rung is also run on each paired seed and compared with that seed's reference run (a
    // `seeds` entry): its error is then measured on several samples, not on one path.
    if (!paired.is_array() || paired.size() > 20)
        r.problem("paired_seeds", "must be a list of up to 20 of the `seeds`");
    else
        for (std::size_t i = 0; i < paired.size(); ++i)
            if (std::find(seeds.begin(), seeds.end(), paired[i]) == seeds.end())
                r.problem("paired_seeds[" + std::to_string(i) + "]",
                          "must be one of `seeds` (its reference run is that seed's)");
    if (!problems.empty()) return;

    std::set<std::string> seen;
    std::map<std::string, std::size_t> generation_of; // one generation per distinct sample
    for (std::size_t t = 0; t < tests.size(); ++t) {
        const std::string field = "tests[" + std::to_string(t) + "]";
        const json& entry = tests[t];
        const json& base = entry.is_object() ? entry.value("spec", json()) : json();
        const std::string label = entry.is_object() && entry.value("label", json()).is_string()
                                      ? entry["label"].get<std::string>()
                                      : "test " + std::to_string(t + 1);
        if (!base.is_object() || !base.contains("sample") || !base["sample"].contains("generate")) {
            problems.push_back({field + ".spec", "must be a test spec whose sample is "
                                                 "{\"generate\": {...}} (seeds vary it)"});
            continue;
        }
        json reference = base;
        for (auto it = ladders.begin(); it != ladders.end(); ++it)
            if (!set_path(reference, it.key(), it.value().back()))
                problems.push_back({"ladders." + it.key(), "is not a dotted path into the spec"});
        struct Variant {
            json factor, value, paired_seed;
        };
        std::vector<Variant> variants = {{"reference", nullptr, nullptr}};
        for (auto it = ladders.begin(); it != ladders.end(); ++it)
            for (std::size_t k = 0; k + 1 < it.value().size(); ++k)
                variants.push_back({it.key(), it.value()[k], nullptr});
        for (const json& seed : seeds) variants.push_back({"seed", seed, nullptr});
        for (const json& seed : paired)
            for (auto it = ladders.begin(); it != ladders.end(); ++it)
                for (std::size_t k = 0; k + 1 < it.value().size(); ++k)
                    variants.push_back({it.key(), it.value()[k], seed});
        for (const auto& [factor, value, paired_seed] : variants) {
            json spec = reference;
            if (factor == "seed")
                spec["sample"]["generate"]["seed"] = value;
            else if (factor != "reference")
                set_path(spec, factor.get<std::string>(), value);
            if (!paired_seed.is_null()) spec["sample"]["generate"]["seed"] = paired_seed;
            spec["name"] =
                label + ": " +
                (factor == "reference" ? std::string("reference")
                                       : factor.get<std::string>() + " = " + value.dump()) +
                (paired_seed.is_null() ? std::string() : " (seed " + paired_seed.dump() + ")");
            json gen = spec["sample"]["generate"];
            gen["kind"] = "generate";
            const std::string key = gen.dump();
            if (!generation_of.count(key)) {
                gen["name"] = label + ": sample";
                check_job(gen, problems, seen, [&](const std::string& f) {
                    return field + ".spec.sample.generate." + f;
                });
                generation_of[key] = plan.jobs.size();
                plan.jobs.push_back({gen, std::nullopt, {{"role", "sample"}, {"test", label}}});
            }
            spec["sample"] = {{"job", placeholder_job}};
            check_job(spec, problems, seen, [&](const std::string& f) {
                return factor == "reference" || factor == "seed"
                           ? field + ".spec." + f
                           : "ladders." + factor.get<std::string>() + " (" + f + ")";
            });
            json tags = {{"test", label}, {"test_index", t}, {"factor", factor}, {"value", value}};
            if (!paired_seed.is_null()) tags["paired_seed"] = paired_seed;
            plan.jobs.push_back({spec, generation_of[key], std::move(tags)});
        }
    }
    plan.canonical["tests"] = tests;
    plan.canonical["ladders"] = ladders;
    plan.canonical["seeds"] = seeds;
    if (!paired.empty()) plan.canonical["paired_seeds"] = paired;
}

// ---- summaries ---------------------------------------------------------------------------

/// Scalar leaves of a summary as dotted keys, in document order.
void flatten(const json& j, const std::string& prefix,
             std::vector<std::pair<std::string, json>>& out) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    } else if (!j.is_array() && !prefix.empty()) {
        out.emplace_back(prefix, j);
    }
}

std::string number_text(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", x);
    return buf;
}

struct Stats {
    double mean = 0, std = 0, min = 0, max = 0, mean_log10 = 0;
};

Stats stats_of(const std::vector<double>& v) {
    Stats s;
    s.min = *std::min_element(v.begin(), v.end());
    s.max = *std::max_element(v.begin(), v.end());
    for (double x : v) {
        s.mean += x / double(v.size());
        s.mean_log10 += std::log10(x) / double(v.size());
    }
    if (v.size() > 1) {
        double ss = 0;
        for (double x : v) ss += (x - s.mean) * (x - s.mean);
        s.std = std::sqrt(ss / double(v.size() - 1));
    }
    return s;
}

json summarise_liquefaction(const CampaignPlan& plan, const std::vector<CampaignRun>& runs) {
    json out_runs = json::array();
    json table_rows = json::array();
    std::vector<double> all_amplitudes = plan.canonical["amplitudes"].get<std::vector<double>>();
    std::vector<double> x, y;
    json per = json::array();
    std::vector<std::vector<double>> n_of(all_amplitudes.size());
    std::vector<std::array<int, 4>> counts(all_amplitudes.size()); // runs, done, liquefied, failed
    for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
        const PlannedJob& pj = plan.jobs[i];
        if (!pj.tags.contains("amplitude")) continue;
        const CampaignRun& run = runs[i];
        const double a = pj.tags["amplitude"].get<double>();
        const std::size_t k = std::size_t(
            std::find(all_amplitudes.begin(), all_amplitudes.end(), a) - all_amplitudes.begin());
        json r = {{"job_id", run.job_id}, {"seed", pj.tags["seed"]}, {"amplitude", a},
                  {"state", run.state},   {"N_liq", nullptr},        {"liquefied", nullptr}};
        std::string result = run.state;
        ++counts[k][0];
        if (run.state == "done" && run.summary.is_object()) {
            ++counts[k][1];
            const bool liquefied = run.summary.value("liquefied", false);
            r["liquefied"] = liquefied;
            if (liquefied && run.summary["N_liq"].is_number()) {
                const double n = run.summary["N_liq"].get<double>();
                r["N_liq"] = n;
                ++counts[k][2];
                n_of[k].push_back(n);
                if (n > 0) {
                    x.push_back(std::log10(n));
                    y.push_back(a);
                }
                result = "N = " + number_text(n);
            } else {
                r["cycles_run"] = run.summary.value("cycles_run", json(nullptr));
                result = "no liquefaction";
                if (r["cycles_run"].is_number())
                    result += " in " + number_text(r["cycles_run"].get<double>()) + " cycles";
            }
            if (run.summary.contains("instability")) r["instability"] = run.summary["instability"];
            if (run.summary.contains("softening_onset"))
                r["softening_onset"] = run.summary["softening_onset"];
        } else if (run.state == "failed") {
            ++counts[k][3];
            r["error"] = run.error.value_or("");
        }
        table_rows.push_back({run.job_id, pj.tags["seed"], a, run.state, r["N_liq"], result});
        out_runs.push_back(std::move(r));
    }
    for (std::size_t k = 0; k < all_amplitudes.size(); ++k) {
        json p = {{"amplitude", all_amplitudes[k]},
                  {"runs", counts[k][0]},
                  {"done", counts[k][1]},
                  {"liquefied", counts[k][2]},
                  {"no_liquefaction", counts[k][1] - counts[k][2]},
                  {"failed", counts[k][3]}};
        if (!n_of[k].empty()) {
            const Stats s = stats_of(n_of[k]);
            p["mean_N"] = s.mean;
            p["std_N"] = s.std;
            p["min_N"] = s.min;
            p["max_N"] = s.max;
            p["mean_log10_N"] = s.mean_log10;
        }
        per.push_back(std::move(p));
    }
    json regression = nullptr;
    if (auto fit = fit_line(x, y))
        regression = {{"slope", fit->slope}, {"intercept", fit->intercept},
                      {"r2", fit->r2},       {"points", fit->points},
                      {"x", "log10 N_liq"},  {"y", "q_cyc/(2 p0)"}};
    json liq = {{"runs", out_runs}, {"per_amplitude", per}, {"regression", regression}};
    if (regression.is_null())
        liq["regression_note"] = "needs liquefied runs at two or more different N; runs that "
                                 "reach the cycle cap are left out";
    return {{"liquefaction", liq},
            {"table",
             {{"columns", {"job_id", "seed", "q_cyc/(2 p0)", "state", "N_liq", "result"}},
              {"rows", table_rows}}}};
}

json summarise_sweep(const CampaignPlan& plan, const std::vector<CampaignRun>& runs) {
    std::vector<std::string> columns = {"job_id", "state"};
    auto column_of = [&](const std::string& name) {
        auto it = std::find(columns.begin(), columns.end(), name);
        if (it != columns.end()) return std::size_t(it - columns.begin());
        columns.push_back(name);
        return columns.size() - 1;
    };
    std::vector<std::vector<std::pair<std::size_t, json>>> cells(runs.size());
    for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
        const json& overrides = plan.jobs[i].tags["overrides"];
        for (auto it = overrides.begin(); it != overrides.end(); ++it)
            cells[i].emplace_back(column_of(it.key()), it.value());
    }
    for (std::size_t i = 0; i < runs.size(); ++i) {
        std::vector<std::pair<std::string, json>> leaves;
        flatten(runs[i].summary, "", leaves);
        for (auto& [key, value] : leaves) cells[i].emplace_back(column_of(key), value);
        if (runs[i].error) cells[i].emplace_back(column_of("error"), *runs[i].error);
    }
    json rows = json::array();
    for (std::size_t i = 0; i < runs.size(); ++i) {
        json row(std::vector<json>(columns.size(), nullptr));
        row[0] = runs[i].job_id;
        row[1] = runs[i].state;
        for (auto& [c, value] : cells[i]) row[c] = value;
        rows.push_back(std::move(row));
    }
    return {{"table", {{"columns", columns}, {"rows", rows}}}};
}

} // namespace

std::string to_string(CampaignKind k) {
    static constexpr std::array<std::string_view, 5> names{
        "liquefaction_curve", "sweep", "accuracy_study", "sample_target", "calibration"};
    return std::string(enum_name(k, names));
}

CampaignPlan plan_stored_campaign(std::string_view text) {
    std::vector<Problem> problems;
    CampaignPlan plan = plan_campaign(parse_stored_json(text), problems);
    throw_stored_problems(std::move(problems));
    return plan;
}

CampaignPlan plan_campaign(const json& spec, std::vector<Problem>& problems, json* schema) {
    CampaignPlan plan;
    SpecReader r(spec, "", problems);
    if (schema) r.describe_into(*schema);
    const std::string kind =
        r.choice("kind", "",
                 {"liquefaction_curve", "sweep", "accuracy_study", "sample_target", "calibration"});
    if (!r.has("kind"))
        r.problem("kind", "is required: liquefaction_curve, sweep, accuracy_study, sample_target "
                          "or calibration");
    plan.name = r.optional_string("name", max_name_bytes).value_or("");
    plan.executor = r.choice("executor", "local", {"local", "slurm"});
    plan.canonical = {{"kind", kind}, {"executor", plan.executor}};
    if (!plan.name.empty()) plan.canonical["name"] = plan.name;
    if (kind == "liquefaction_curve") {
        plan.kind = CampaignKind::liquefaction_curve;
        plan_liquefaction(r, plan, problems);
    } else if (kind == "sweep") {
        plan.kind = CampaignKind::sweep;
        plan_sweep(r, plan, problems);
    } else if (kind == "accuracy_study") {
        plan.kind = CampaignKind::accuracy_study;
        plan_accuracy(r, plan, problems);
    } else if (kind == "sample_target") {
        plan.kind = CampaignKind::sample_target;
        plan_sample_target(r, plan, problems);
    } else if (kind == "calibration") {
        plan.kind = CampaignKind::calibration;
        plan_calibration(r, plan, problems);
    }
    r.finish();
    if (plan.jobs.size() > max_campaign_jobs)
        problems.push_back({"", "expands into " + std::to_string(plan.jobs.size()) +
                                    " jobs; at most " + std::to_string(max_campaign_jobs)});
    if (!problems.empty()) plan.jobs.clear();
    return plan;
}

json summarise_campaign(const CampaignPlan& plan, const std::vector<CampaignRun>& runs) {
    if (runs.size() != plan.jobs.size())
        throw std::invalid_argument("summarise_campaign: " + std::to_string(runs.size()) +
                                    " runs for " + std::to_string(plan.jobs.size()) +
                                    " planned jobs");
    if (plan.kind == CampaignKind::accuracy_study || is_adaptive(plan.kind))
        throw std::invalid_argument("summarise_campaign: an accuracy study is summarised from "
                                    "its curves (analysis/accuracy.hpp), an adaptive campaign by "
                                    "its replay (jobs/adaptive_campaign.hpp)");
    return plan.kind == CampaignKind::liquefaction_curve ? summarise_liquefaction(plan, runs)
                                                         : summarise_sweep(plan, runs);
}

std::optional<LineFit> fit_line(const std::vector<double>& x, const std::vector<double>& y) {
    const std::size_t n = x.size();
    if (n < 2 || y.size() != n) return std::nullopt;
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < n; ++i) {
        mx += x[i] / double(n);
        my += y[i] / double(n);
    }
    double sxx = 0, sxy = 0, syy = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
        syy += (y[i] - my) * (y[i] - my);
    }
    if (!(sxx > 1e-300)) return std::nullopt;
    LineFit f;
    f.slope = sxy / sxx;
    f.intercept = my - f.slope * mx;
    f.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
    f.points = n;
    return f;
}

} // namespace vsl::jobs
