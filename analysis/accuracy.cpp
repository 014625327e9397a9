#include "analysis/accuracy.hpp"

#include "analysis/compare.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace vsl::analysis {

namespace {

using nlohmann::json;

// The metrics of issue 7, in table order. "second" is eps_v (drained) or p' (otherwise).
const std::vector<std::string> curve_metrics = {"q_peak",     "second_at_5pct", "second_at_10pct",
                                                "q_residual", "q_rms",          "second_rms"};
// A cyclic test's answer is its N_liq, which spans decades: its error is log10(N / N_ref).
const std::vector<std::string> cyclic_metrics = {"n_liq_log10"};

/// What a test's runs are compared by: their curves against axial strain, or their N_liq.
enum class Reading { drained, undrained, cyclic };

Reading reading_of(const json& spec) {
    const std::string kind = spec.value("kind", "");
    return kind == "drained" ? Reading::drained
                             : (kind == "cyclic_undrained" ? Reading::cyclic : Reading::undrained);
}

const std::vector<std::string>& metrics_of(Reading r) {
    return r == Reading::cyclic ? cyclic_metrics : curve_metrics;
}

const std::vector<double>& second_of(const TestCurves& c, bool drained) {
    return drained ? c.eps_v : c.p_kPa;
}

/// y at x (curves rising in x), std::nullopt beyond the curve's range.
std::optional<double> value_at(const std::vector<double>& x, const std::vector<double>& y,
                               double at) {
    if (x.size() < 2 || at < x.front() || at > x.back()) return std::nullopt;
    return resample(x, y, {at})[0];
}

/// The errors of `run` against `ref`. q errors are relative to the reference's peak q and p'
/// errors to its initial p' (a liquefying sample's p' and residual q go to zero, where a
/// relative error means nothing); eps_v errors are absolute (a strain near zero has no useful
/// relative error either).
json errors_of(const TestCurves& run, const TestCurves& ref, bool drained) {
    json e = json::object();
    const auto& s_run = second_of(run, drained);
    const auto& s_ref = second_of(ref, drained);
    const double qp_ref = *std::max_element(ref.q_kPa.begin(), ref.q_kPa.end());
    const double qp = *std::max_element(run.q_kPa.begin(), run.q_kPa.end());
    e["q_peak"] = (qp - qp_ref) / qp_ref;
    for (auto [key, at] : {std::pair{"second_at_5pct", 0.05}, std::pair{"second_at_10pct", 0.10}}) {
        const auto a = value_at(run.eps1, s_run, at), b = value_at(ref.eps1, s_ref, at);
        e[key] = a && b ? json(drained ? *a - *b : (*a - *b) / ref.p_kPa.front()) : json(nullptr);
    }
    try {
        const std::vector<Curve> q = {{"ref", ref.eps1, ref.q_kPa}, {"run", run.eps1, run.q_kPa}};
        const Comparison cq = compare_curves(q, 0, 200);
        const double end = cq.grid.back();
        e["q_residual"] = (cq.y[1].back() - cq.y[0].back()) / qp_ref;
        e["q_rms"] = cq.metrics[1].rms / qp_ref;
        const std::vector<Curve> s = {{"ref", ref.eps1, s_ref}, {"run", run.eps1, s_run}};
        const Comparison cs = compare_curves(s, 0, 200);
        double scale = 0;
        for (double v : cs.y[0]) scale = std::max(scale, std::abs(v));
        e["second_rms"] = scale > 0 ? json(cs.metrics[1].rms / scale) : json(nullptr);
        e["common_eps1"] = end;
    } catch (const std::invalid_argument& ex) {
        e["curve_problem"] = ex.what();
    }
    return e;
}

/// A cyclic run's N_liq against the reference's. A run that did not liquefy within its cap has
/// only a bound: N > cycles run, so its error is at least log10(cycles_run / N_ref); it is
/// "censored" and can never be shown below the scatter. A reference that did not liquefy
/// leaves nothing to compare with.
json n_liq_errors_of(const json& run, const json& ref) {
    json e = json::object();
    if (!ref.value("liquefied", false) || !ref["N_liq"].is_number()) {
        e["n_liq_problem"] = "the reference run did not liquefy within its cycles";
        return e;
    }
    const double n_ref = ref["N_liq"];
    e["n_liq_reference"] = n_ref;
    if (run.value("liquefied", false) && run["N_liq"].is_number()) {
        e["n_liq"] = run["N_liq"];
        e["n_liq_log10"] = std::log10(run["N_liq"].get<double>() / n_ref);
    } else {
        e["censored"] = true;
        e["n_liq_at_least_log10"] = std::log10(run.value("cycles_run", 0.0) / n_ref);
    }
    return e;
}

/// The typical difference between two seeds: RMS over the other seeds of their errors (a seed
/// that did not liquefy counts with its bound, which can only make the scatter smaller).
json scatter_of(const std::vector<json>& seed_errors, const std::vector<std::string>& metrics) {
    json s = json::object();
    for (const std::string& m : metrics) {
        double sum = 0;
        int n = 0;
        for (const json& e : seed_errors) {
            const std::string key = e.contains("censored") ? "n_liq_at_least_log10" : m;
            if (e.contains(key) && e[key].is_number()) {
                sum += e[key].get<double>() * e[key].get<double>();
                ++n;
            }
        }
        s[m] = n ? json(std::sqrt(sum / n)) : json(nullptr);
    }
    return s;
}

/// A rung's errors over the samples it ran on (its own seed's and each paired seed's, each
/// against the reference run on the same sample): per metric, the RMS over them.
json rms_over_samples(const std::vector<const json*>& per_sample,
                      const std::vector<std::string>& metrics) {
    json out = json::object();
    for (const json* e : per_sample)
        if (e->contains("censored")) out["censored"] = true;
    for (const std::string& m : metrics) {
        double sum = 0;
        int n = 0;
        for (const json* e : per_sample)
            if (e->contains(m) && (*e)[m].is_number()) {
                sum += (*e)[m].get<double>() * (*e)[m].get<double>();
                ++n;
            }
        if (n) out[m] = std::sqrt(sum / n);
    }
    return out;
}

/// The seed of the sample a planned test ran on (its generation job's).
json sample_seed(const jobs::CampaignPlan& plan, std::size_t i) {
    const auto& of = plan.jobs[i].sample_of;
    return of ? plan.jobs[*of].spec.value("seed", json()) : json();
}

/// The table's error columns: the curve metrics, then the cyclic one.
const std::vector<std::string> table_metrics = [] {
    std::vector<std::string> all = curve_metrics;
    all.insert(all.end(), cyclic_metrics.begin(), cyclic_metrics.end());
    return all;
}();

bool below(const json& errors, const json& scatter, const std::vector<std::string>& metrics) {
    if (errors.contains("censored") || errors.contains("n_liq_problem")) return false;
    for (const std::string& m : metrics) {
        if (!errors.contains(m) || !errors[m].is_number()) continue;
        if (!scatter[m].is_number()) return false;
        if (std::abs(errors[m].get<double>()) > scatter[m].get<double>()) return false;
    }
    return true;
}

json cell(const json& errors, const std::string& m) {
    return errors.contains(m) ? errors[m] : json(nullptr);
}

/// What each error metric of the study's table measures.
json metric_descriptions() {
    return {{"q_peak", "relative error of the peak deviator stress"},
            {"second_at_5pct", "at eps1 = 5 %: eps_v error (absolute; drained) or p' error "
                               "/ initial p' (undrained)"},
            {"second_at_10pct", "the same at eps1 = 10 %"},
            {"q_residual", "error of q at the end of the common strain range / reference "
                           "peak q"},
            {"q_rms", "RMS of the q curve's error over the common range / reference peak q"},
            {"second_rms", "RMS of the eps_v (or p') curve's error / its largest magnitude"},
            {"scatter", "RMS over the other seeds of their errors against the reference "
                        "seed, at the reference setting"},
            {"n_liq_log10", "cyclic tests: log10 of N_liq over the reference's (a run that "
                            "did not liquefy within its cap is censored: never below the "
                            "scatter)"},
            {"errors_over_samples",
             "with paired_seeds: per metric, the RMS of a rung's errors over its samples, each "
             "against the reference run on the same sample; the rung is judged on these"}};
}

/// Per setting, the cheapest rung such that it and every costlier one are below the scatter
/// (rungs are listed cheap to costly; the reference is the costliest).
json cheapest_below_scatter(const std::map<std::string, std::vector<std::pair<json, bool>>>& rungs,
                            const json& ladders) {
    json recommended = json::object();
    for (const auto& [factor, list] : rungs) {
        json pick = ladders[factor].back();
        for (auto it = list.rbegin(); it != list.rend() && it->second; ++it) pick = it->first;
        recommended[factor] = pick;
    }
    return recommended;
}

} // namespace

json summarise_accuracy(const jobs::CampaignPlan& plan, const std::vector<jobs::CampaignRun>& runs,
                        const std::vector<std::optional<TestCurves>>& curves) {
    if (runs.size() != plan.jobs.size() || curves.size() != plan.jobs.size())
        throw std::invalid_argument("summarise_accuracy: one run and one curve set per job");
    const json& tests_spec = plan.canonical["tests"];
    json tests = json::array();
    json table_rows = json::array();
    json plot_series = json::array();
    for (std::size_t t = 0; t < tests_spec.size(); ++t) {
        std::vector<std::size_t> members;
        std::optional<std::size_t> ref;
        std::map<std::string, std::size_t> ref_of_seed; // a paired seed -> its reference run
        for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
            const json& tags = plan.jobs[i].tags;
            if (tags.value("test_index", json()) != json(t)) continue;
            members.push_back(i);
            if (tags["factor"] == "reference") ref = i;
            if (tags["factor"] == "seed") ref_of_seed[tags["value"].dump()] = i;
        }
        const std::string label = plan.jobs[members.front()].tags["test"];
        const Reading reading = reading_of(plan.jobs[members.front()].spec);
        const bool drained = reading == Reading::drained;
        const auto& metrics = metrics_of(reading);
        // The error the plot shows against wall time.
        const std::string plotted = reading == Reading::cyclic ? "n_liq_log10" : "q_rms";
        json test = {
            {"label", label},
            {"second", reading == Reading::cyclic ? "N_liq" : (drained ? "eps_v" : "p_kPa")}};
        // A cyclic test is compared by its summary's N_liq, a monotonic one by its curves.
        auto finished = [&](std::size_t i) {
            return reading == Reading::cyclic
                       ? runs[i].state == "done" && runs[i].summary.is_object()
                       : curves[i].has_value();
        };
        if (!ref || !finished(*ref)) {
            test["note"] = "the reference run has not finished: no errors yet";
            tests.push_back(test);
            continue;
        }
        const double ref_wall = runs[*ref].wall_s;
        std::vector<json> seed_errors;
        std::map<std::size_t, json> errors;
        // rung (factor and value) -> its runs with errors, its own seed's first
        std::map<std::string, std::vector<std::size_t>> samples_of;
        auto rung_key = [&](std::size_t i) {
            return plan.jobs[i].tags["factor"].dump() + plan.jobs[i].tags["value"].dump();
        };
        for (std::size_t i : members) {
            if (!finished(i)) continue;
            const json& tags = plan.jobs[i].tags;
            std::size_t against = *ref;
            if (tags.contains("paired_seed")) {
                const auto r = ref_of_seed.find(tags["paired_seed"].dump());
                if (r == ref_of_seed.end() || !finished(r->second)) continue;
                against = r->second;
            }
            errors[i] = reading == Reading::cyclic
                            ? n_liq_errors_of(runs[i].summary, runs[against].summary)
                            : errors_of(*curves[i], *curves[against], drained);
            if (tags["factor"] == "seed") seed_errors.push_back(errors[i]);
            samples_of[rung_key(i)].push_back(i);
        }
        const json scatter = scatter_of(seed_errors, metrics);
        json rows = json::array();
        std::map<std::string, json> series; // factor -> [[wall_s, |plotted error|], ...]
        std::map<std::string, std::vector<std::pair<json, bool>>> rungs; // factor -> (value, ok)
        for (std::size_t i : members) {
            const json& tags = plan.jobs[i].tags;
            const std::string factor = tags["factor"];
            const bool paired_run = tags.contains("paired_seed");
            json row = {{"job_id", runs[i].job_id},
                        {"factor", factor},
                        {"value", tags["value"]},
                        {"state", runs[i].state}};
            if (paired_run) row["paired_seed"] = tags["paired_seed"];
            if (errors.count(i)) {
                const json& e = errors[i];
                row["wall_s"] = runs[i].wall_s;
                row["speedup"] = runs[i].wall_s > 0 ? json(ref_wall / runs[i].wall_s) : json();
                // Steps x spheres: the cost a loaded machine's wall time cannot blur.
                const json& sm = runs[i].summary;
                if (sm.is_object() && sm.contains("steps")) {
                    row["steps"] = sm["steps"];
                    const double spheres = sm.value("sample", json::object()).value("spheres", 0.0);
                    row["particle_steps"] = sm["steps"].get<double>() * spheres;
                }
                row["errors"] = e;
                const bool varied = factor != "reference" && factor != "seed";
                // A rung run on paired seeds is judged on its RMS error over those samples.
                const json* judged = &e;
                json over_samples;
                if (varied && !paired_run && samples_of[rung_key(i)].size() > 1) {
                    std::vector<const json*> per_sample;
                    json seeds = json::array();
                    for (std::size_t k : samples_of[rung_key(i)]) {
                        per_sample.push_back(&errors[k]);
                        seeds.push_back(sample_seed(plan, k));
                    }
                    over_samples = rms_over_samples(per_sample, metrics);
                    row["errors_over_samples"] = over_samples;
                    row["samples"] = seeds;
                    judged = &over_samples;
                }
                const bool ok = factor == "reference" || below(*judged, scatter, metrics);
                row["below_scatter"] = factor == "seed" || paired_run ? json() : json(ok);
                if (varied && !paired_run) {
                    const json err = judged->value(plotted, json());
                    if (err.is_number() && err.get<double>() != 0)
                        series[factor].push_back(json::array(
                            {runs[i].wall_s, std::abs(err.get<double>()), tags["value"]}));
                    rungs[factor].emplace_back(tags["value"], ok);
                }
            }
            json trow = {label,
                         factor,
                         tags["value"],
                         sample_seed(plan, i),
                         runs[i].state,
                         row.value("wall_s", json()),
                         row.value("particle_steps", json())};
            for (const std::string& m : table_metrics)
                trow.push_back(errors.count(i) ? cell(errors[i], m) : json());
            trow.push_back(row.value("below_scatter", json()));
            table_rows.push_back(trow);
            rows.push_back(std::move(row));
        }
        const json recommended = cheapest_below_scatter(rungs, plan.canonical["ladders"]);
        for (auto& [factor, points] : series)
            plot_series.push_back(
                {{"test", label}, {"label", factor}, {"metric", plotted}, {"points", points}});
        plot_series.push_back({{"test", label},
                               {"label", "seed scatter"},
                               {"metric", plotted},
                               {"level", scatter[plotted]},
                               {"reference_wall_s", ref_wall}});
        test["reference_job"] = runs[*ref].job_id;
        test["reference_wall_s"] = ref_wall;
        test["scatter"] = scatter;
        test["runs"] = rows;
        test["recommended"] = recommended;
        tests.push_back(std::move(test));
    }
    json columns = {"test", "factor", "value", "seed", "state", "wall_s", "particle_steps"};
    for (const std::string& m : table_metrics) columns.push_back(m);
    columns.push_back("below_scatter");
    return {{"table", {{"columns", columns}, {"rows", table_rows}}},
            {"accuracy",
             {{"tests", tests},
              {"metrics", metric_descriptions()},
              {"plot",
               {{"x", "wall time of the test, s"},
                {"y", "q curve RMS error / reference peak q"},
                {"y_cyclic", "|log10 N_liq / reference N_liq|"},
                {"log_x", true},
                {"log_y", true},
                {"series", plot_series}}}}}};
}

} // namespace vsl::analysis
