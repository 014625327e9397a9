#include "regress/regress.hpp"

#include "jobs/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>

namespace vsl::regress {

namespace {

using nlohmann::json;

std::string value_text(const json& v) {
    if (v.is_number()) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
        return buf;
    }
    return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string number_text(double x, const char* format) {
    char buf[32];
    std::snprintf(buf, sizeof buf, format, x);
    return buf;
}

json to_json(const Check& c) {
    json j = {{"quantity", c.quantity}, {"baseline", c.baseline}, {"now", c.now}, {"pass", c.pass}};
    if (c.diff) j["diff"] = *c.diff;
    if (c.allowed) j["allowed"] = *c.allowed;
    if (!c.note.empty()) j["note"] = c.note;
    return j;
}

json to_json(const SceneResult& r) {
    json checks = json::array();
    for (const auto& c : r.checks) checks.push_back(to_json(c));
    json j = {{"scene", r.scene}, {"pass", r.pass()}, {"wall_s", r.wall_s}, {"checks", checks}};
    if (!r.error.empty()) j["error"] = r.error;
    return j;
}

/// Runs one scene's job here; a failed job is a result with its reason, not an exception.
std::optional<jobs::JobOutput> run_scene(const Scene& scene, int threads, SceneResult& result) {
    const auto t0 = std::chrono::steady_clock::now();
    std::optional<jobs::JobOutput> out;
    try {
        // load_suite validated every scene; a problem here is still the scene's error.
        const jobs::JobSpec spec =
            jobs::parse_stored_spec(with_threads(scene.spec, threads).dump());
        out = jobs::run_job(spec, {});
    } catch (const std::exception& e) {
        result.error = e.what();
    }
    result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

void print_verdict(std::FILE* out, const SceneResult& r, bool update) {
    const std::size_t n = r.checks.size(), bad = r.failures();
    if (!r.error.empty())
        std::fprintf(out, "FAILED  the job stopped: %s\n", r.error.c_str());
    else if (update)
        std::fprintf(out, "recorded (%zu checks, %zu changed beyond tolerance; %.1f s)\n", n, bad,
                     r.wall_s);
    else if (bad == 0)
        std::fprintf(out, "pass    (%zu checks; %.1f s)\n", n, r.wall_s);
    else
        std::fprintf(out, "DRIFT   (%zu of %zu checks beyond tolerance; %.1f s)\n", bad, n,
                     r.wall_s);
    std::fflush(out);
}

void write_report(const std::string& file, const std::vector<SceneResult>& results) {
    json scenes = json::array();
    for (const auto& r : results) scenes.push_back(to_json(r));
    std::ofstream f(file);
    f << json{{"scenes", scenes}}.dump(1) << "\n";
    if (!f) throw SuiteError("cannot write the report " + file);
}

} // namespace

std::size_t SceneResult::failures() const {
    return static_cast<std::size_t>(
        std::count_if(checks.begin(), checks.end(), [](const Check& c) { return !c.pass; }));
}

json with_threads(json spec, int threads) {
    spec["numerics"]["threads"] = threads;
    if (spec.contains("sample") && spec["sample"].contains("generate"))
        spec["sample"]["generate"]["numerics"]["threads"] = threads;
    return spec;
}

std::string difference_table(const std::vector<SceneResult>& results) {
    std::vector<std::vector<std::string>> rows = {
        {"scene", "quantity", "baseline", "now", "diff", "tolerance"}};
    for (const auto& r : results)
        for (const auto& c : r.checks) {
            if (c.pass) continue;
            rows.push_back({r.scene, c.quantity, c.in_baseline ? value_text(c.baseline) : "-",
                            c.in_now ? value_text(c.now) : "-",
                            c.diff ? number_text(*c.diff, "%+.3g") : c.note,
                            c.allowed ? number_text(*c.allowed, "%.3g") : "exact"});
        }
    if (rows.size() == 1) return {};
    std::vector<std::size_t> width(rows[0].size(), 0);
    for (const auto& row : rows)
        for (std::size_t k = 0; k < row.size(); ++k) width[k] = std::max(width[k], row[k].size());
    std::string text;
    for (const auto& row : rows) {
        std::string line;
        for (std::size_t k = 0; k < row.size(); ++k) {
            // names left-aligned, numbers right-aligned
            const std::string pad(width[k] - row[k].size(), ' ');
            line += k < 2 ? row[k] + pad : pad + row[k];
            if (k + 1 < row.size()) line += "  ";
        }
        while (!line.empty() && line.back() == ' ') line.pop_back();
        text += line + "\n";
    }
    return text;
}

int run_regress(const RegressOptions& o, std::FILE* out, std::FILE* err) {
    std::vector<SceneResult> results;
    try {
        const Suite suite = load_suite(o.suite_dir, o.only);
        // Every baseline is read before anything runs: a missing or bad one stops the suite now.
        std::vector<std::optional<Baseline>> baselines;
        for (const auto& s : suite.scenes)
            baselines.push_back(o.update ? previous_baseline(s) : std::optional(load_baseline(s)));

        for (std::size_t i = 0; i < suite.scenes.size(); ++i) {
            const Scene& scene = suite.scenes[i];
            std::fprintf(out, "%-24s ", scene.name.c_str());
            std::fflush(out);
            SceneResult r;
            r.scene = scene.name;
            const auto output = run_scene(scene, o.threads, r);
            if (output && baselines[i]) r.checks = compare(*baselines[i], *output, suite.rules);
            if (output && o.update) {
                save_baseline(scene, make_baseline(scene.kind, *output, suite.rules,
                                                   baselines[i] ? &*baselines[i] : nullptr));
            }
            print_verdict(out, r, o.update);
            results.push_back(std::move(r));
        }
        if (!o.report_file.empty()) write_report(o.report_file, results);
    } catch (const SuiteError& e) {
        std::fprintf(err, "vsl regress: %s\n", e.what());
        return 2;
    }

    const std::string table = difference_table(results);
    const auto drifted = std::count_if(results.begin(), results.end(),
                                       [](const SceneResult& r) { return r.failures() > 0; });
    const auto failed = std::count_if(results.begin(), results.end(),
                                      [](const SceneResult& r) { return !r.error.empty(); });
    if (!table.empty())
        std::fprintf(out, "\n%s\n%s",
                     o.update ? "changes now recorded in the baselines:" : "beyond tolerance:",
                     table.c_str());
    std::fprintf(out, "\n%zu scene%s: ", results.size(), results.size() == 1 ? "" : "s");
    if (o.update)
        std::fprintf(out, "%zu baseline%s written to %s%s\n", results.size() - failed,
                     results.size() - failed == 1 ? "" : "s",
                     (o.suite_dir / "baselines").string().c_str(),
                     failed ? ", the failed jobs' left as they were" : "");
    else if (drifted + failed == 0)
        std::fprintf(out, "all within tolerance\n");
    else
        std::fprintf(out,
                     "%ld drifted, %ld failed; if the change is intended, record it with "
                     "`vsl regress %s --update`\n",
                     static_cast<long>(drifted), static_cast<long>(failed),
                     o.suite_dir.string().c_str());
    return failed > 0 || (!o.update && drifted > 0) ? 1 : 0;
}

} // namespace vsl::regress
