// `vsl study stability`: the stiff and extreme cases, run in this process, each either running
// with its energy balance closed or stopping with the cause and the remedy; then the critical
// step of each case's sample against the largest fixed step that stays bounded (issue 19).
#include "apps/vsl/commands.hpp"
#include "jobs/stability_study.hpp"

#include <cstdio>

namespace vsl::cli {

namespace {

using nlohmann::json;

/// The outcome of every case, one line each; counts the cases that did not go as stated.
json run_outcomes(const std::vector<jobs::StabilityCase>& cases, int& unexpected) {
    json table = json::array();
    std::printf("%-15s %-8s %-11s %8s  %s\n", "case", "outcome", "as stated", "wall s",
                "energy error / diagnosis");
    for (const auto& c : cases) {
        const jobs::StabilityOutcome o = jobs::run_stability_case(c);
        unexpected += o.as_expected ? 0 : 1;
        std::printf("%-15s %-8s %-11s %8.1f  %s\n", o.name.c_str(), o.stable ? "ran" : "stopped",
                    o.as_expected ? "yes" : "NO", o.wall_s,
                    o.stable ? std::to_string(o.energy_error).c_str() : o.error.c_str());
        std::fflush(stdout);
        json row = jobs::to_json(o);
        row["description"] = c.description;
        table.push_back(row);
    }
    return table;
}

/// Each trial of a case's bisection: where the bound was found, and by which criterion.
void print_history(const jobs::StepStudy& st) {
    for (const StepTrial& t : st.history)
        std::printf("    dt %11.4g s = %5.3f of the linear limit: %-9s energy error %9.3g, mean "
                    "stress %9.4g Pa\n",
                    t.dt, t.dt / st.linear_dt, t.bounded ? "bounded" : "unbounded", t.energy_error,
                    t.mean_stress);
}

/// The cases named by --case (a comma-separated list), or all.
std::vector<jobs::StabilityCase> selected(std::vector<jobs::StabilityCase> cases, const Args& a) {
    if (!a.options.count("case")) return cases;
    const std::string list = "," + a.options.at("case") + ",";
    std::vector<jobs::StabilityCase> kept;
    for (auto& c : cases)
        if (list.find("," + c.name + ",") != std::string::npos) kept.push_back(std::move(c));
    return kept;
}

/// Per case: the bisected stable step, the estimate and the default, and their ratios.
json run_steps(const std::vector<jobs::StabilityCase>& cases, std::int64_t steps, bool print_trials,
               int& out_of_bounds) {
    json table = json::array();
    std::printf("\ncritical step: the largest fixed step bounded over %lld steps of drained "
                "loading (the test's rate, at most 2 %% axial strain; energy balance 2 %%, mean "
                "stress 25 %%) against the estimate\n",
                static_cast<long long>(steps));
    std::printf("%-15s %11s %11s %11s %8s %8s %6s %8s\n", "case", "bounded s", "unbounded s",
                "estimate s", "est/bis", "dflt/bis", "within", "wall s");
    for (const auto& c : cases) {
        const jobs::StepStudy st = jobs::bisect_case_step(c, steps);
        if (!st.bisected) {
            std::printf("%-15s not bisected: %s\n", st.name.c_str(), st.error.c_str());
        } else {
            out_of_bounds += st.within_bounds() ? 0 : 1;
            std::printf("%-15s %11.4g %11.4g %11.4g %8.3f %8.3f %6s %8.1f\n", st.name.c_str(),
                        st.bounded_dt, st.unbounded_dt, st.estimate, st.estimate / st.bounded_dt,
                        st.default_dt / st.bounded_dt, st.within_bounds() ? "yes" : "NO",
                        st.wall_s);
            if (print_trials) print_history(st);
        }
        std::fflush(stdout);
        table.push_back(jobs::to_json(st));
    }
    return table;
}

} // namespace

/// `vsl study stability [--full] [--no-steps] [--steps N] [--case A,B] [--trials] [--json FILE]`.
int cmd_study(const Args& a) {
    if (a.positional.size() == 1 && a.positional[0] == "accuracy") return cmd_study_accuracy(a);
    if (a.positional.size() == 1 && a.positional[0] == "protocol") return cmd_study_protocol(a);
    if (a.positional.size() != 1 || a.positional[0] != "stability")
        throw UsageError("study needs a study name: stability, accuracy or protocol");
    const bool full = a.has("full");
    int unexpected = 0, out_of_bounds = 0;
    auto cases = selected(jobs::stability_cases(!full), a);
    const auto extra = selected(jobs::step_cases(!full), a);
    if (cases.empty() && extra.empty())
        throw UsageError("--case names no case of the study: " + a.options.at("case"));
    json out = {{"cases", run_outcomes(cases, unexpected)}};
    if (!a.has("no-steps")) {
        for (const auto& c : extra) cases.push_back(c);
        const int steps = int_option(a, "steps", 20000, 1000, 10000000);
        out["critical_step"] = run_steps(cases, steps, a.has("trials"), out_of_bounds);
    }
    if (a.options.count("json")) {
        std::FILE* f = std::fopen(a.options.at("json").c_str(), "w");
        if (!f) throw std::runtime_error("cannot write " + a.options.at("json"));
        std::fputs(out.dump(1).c_str(), f);
        std::fclose(f);
    }
    return unexpected == 0 && out_of_bounds == 0 ? 0 : 1;
}

} // namespace vsl::cli
