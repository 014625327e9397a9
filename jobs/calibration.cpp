// A calibration's search (section 4.2), replayed from the stored results.
//
// Each stage runs `batch` independent NLopt local optimisers (derivative-free: Subplex by
// default) from spread starts; a batch is the next point each live optimiser asks for, so
// `batch` evaluations run in parallel. NLopt's API is sequential (it calls the objective and
// waits): an optimiser is rebuilt and rerun over the values it has had so far, and the first
// point it asks beyond them is the one to evaluate; the callback then stops it (forced_stop).
// NLopt's local methods are deterministic, so the rerun asks the same points again.
//
// The objective is noisy (a packing is one draw of many). It copes by common random numbers
// (every evaluation uses the same seeds, so two parameter sets differ by their effect, not by
// their packings), by averaging `draws` seeds per evaluation, and by a resolution (xtol) of a
// fraction of each range below which the optimisers stop chasing differences.
#include "jobs/calibration.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>

namespace vsl::jobs {

namespace {

using nlohmann::json;
using namespace calibration;

/// A failed or infeasible evaluation's value: worse than any fit (errors are fractions of the
/// references' ranges, so of order 0.01 to 1).
constexpr double penalty = 10;

struct Eval {
    std::size_t stage = 0, optimiser = 0, index = 0;
    std::size_t batch = 0; ///< the batch (one round of every live optimiser) it ran in
    std::vector<double> x;
    double objective = penalty, overall = penalty;
    json errors = json::object(); ///< term -> RMS over references
    std::vector<std::int64_t> jobs;
    std::string state = "done"; ///< done, failed, infeasible
    std::string note;
    double job_s = 0, ended_s = 0;
};

nlopt::algorithm algorithm_of(const std::string& m) {
    if (m == "bobyqa") return nlopt::LN_BOBYQA;
    if (m == "cobyla") return nlopt::LN_COBYLA;
    if (m == "neldermead") return nlopt::LN_NELDERMEAD;
    return nlopt::LN_SBPLX;
}

/// One local optimiser of a stage, rerun over its history to get its next request.
struct Optimiser {
    std::vector<double> start;
    long long budget = 0;
    std::vector<std::pair<std::vector<double>, double>> history;
    bool finished = false;
};

struct AskData {
    const Optimiser* o;
    std::size_t calls = 0;
    std::vector<double> pending;
    const std::vector<Eval>* known; ///< this stage's evaluated points, reused when asked again
    const std::vector<double>* base;
    const std::vector<std::size_t>* dims;
    std::vector<std::pair<std::vector<double>, double>> reused;
};

std::vector<double> full_x(const std::vector<double>& base, const std::vector<std::size_t>& dims,
                           const std::vector<double>& sub) {
    std::vector<double> x = base;
    for (std::size_t k = 0; k < dims.size(); ++k) x[dims[k]] = sub[k];
    return x;
}

double ask_callback(const std::vector<double>& x, std::vector<double>&, void* data) {
    AskData& d = *static_cast<AskData*>(data);
    const std::size_t i = d.calls++;
    if (i < d.o->history.size()) return d.o->history[i].second;
    const std::vector<double> fx = full_x(*d.base, *d.dims, x);
    for (const Eval& e : *d.known)
        if (e.x == fx) {
            d.reused.emplace_back(x, e.objective);
            return e.objective;
        }
    d.pending = x;
    throw nlopt::forced_stop();
}

/// The optimiser's next point (sub-vector), or nullopt when it has finished.
std::optional<std::vector<double>> ask(Optimiser& o, const Setup& s, const Stage& st,
                                       const std::vector<double>& base,
                                       const std::vector<Eval>& known) {
    const std::size_t n = st.params.size();
    nlopt::opt opt(algorithm_of(s.method), unsigned(n));
    std::vector<double> lo, hi, step, xtol;
    for (std::size_t k : st.params) {
        const Parameter& p = s.params[k];
        lo.push_back(p.lo);
        hi.push_back(p.hi);
        step.push_back(0.25 * (p.hi - p.lo) / double(st.pass)); // later passes refine
        xtol.push_back(s.resolution * (p.hi - p.lo));
    }
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_initial_step(step);
    opt.set_xtol_abs(xtol);
    opt.set_maxeval(int(o.budget));
    AskData d{&o, 0, {}, &known, &base, &st.params, {}};
    opt.set_min_objective(ask_callback, &d);
    std::vector<double> x = o.start;
    double f = 0;
    try {
        opt.optimize(x, f);
    } catch (const nlopt::forced_stop&) {
    } catch (const std::exception&) {
        // roundoff-limited or similar: the optimiser has ended with what it has.
    }
    // A point asked again is answered from its first evaluation, without new jobs.
    for (auto& r : d.reused) o.history.push_back(std::move(r));
    if (d.pending.empty()) {
        o.finished = true;
        return std::nullopt;
    }
    return d.pending;
}

/// Starts spread over the box: the first optimiser at the given start, the others on a
/// Kronecker sequence (golden-ratio steps) from it, so that the batch looks in different places;
/// in later passes, which refine, within 1/pass of the range around it.
std::vector<double> start_of(const Setup& s, const Stage& st, const std::vector<double>& base,
                             std::size_t k) {
    std::vector<double> x;
    for (std::size_t j = 0; j < st.params.size(); ++j) {
        const Parameter& p = s.params[st.params[j]];
        const double u = std::fmod(double(k) * std::fmod(0.6180339887 * double(j + 1), 1.0), 1.0);
        const double range = p.hi - p.lo;
        const double from = base[st.params[j]];
        const double at = st.pass == 1 ? std::fmod((from - p.lo) / range + u, 1.0) * range + p.lo
                                       : from + (u - 0.5) * range / double(st.pass);
        x.push_back(k == 0 ? from : std::clamp(at, p.lo + 0.05 * range, p.hi - 0.05 * range));
    }
    return x;
}

/// The evaluation's objective over `terms`: sqrt(mean over references and terms of e^2), e the
/// term's error averaged over the draws.
double objective_of(const std::vector<json>& per_ref, const std::vector<std::string>& terms) {
    double sum = 0;
    std::size_t n = 0;
    for (const json& e : per_ref)
        for (const std::string& t : terms) {
            sum += std::pow(e[t].get<double>(), 2);
            ++n;
        }
    return n ? std::sqrt(sum / double(n)) : penalty;
}

/// Reads one evaluation's finished jobs (references x draws, in that order) into `e`.
void score(Eval& e, const Setup& s, const Stage& st, const std::vector<CampaignRun>& runs,
           std::size_t first, const std::vector<PlannedJob>& jobs, const ErrorsOf& errors_of) {
    std::vector<json> per_ref;
    for (std::size_t r = 0; r < s.refs.size(); ++r) {
        json mean = {{"q", 0.0}, {"ev", 0.0}, {"q_end", 0.0}, {"q_start", 0.0}};
        for (long long d = 0; d < s.draws; ++d) {
            const std::size_t i = first + r * std::size_t(s.draws) + std::size_t(d);
            const CampaignRun& run = runs[i];
            e.jobs.push_back(run.job_id);
            e.job_s += run.wall_s;
            e.ended_s = std::max(e.ended_s, run.ended_s);
            const json err = run.state == "done" && errors_of ? errors_of(run, jobs[i]) : json();
            if (!err.is_object() || err.contains("error")) {
                e.state = "failed";
                e.note = "job " + std::to_string(run.job_id) + ": " +
                         (run.state != "done" ? run.state + " " + run.error.value_or("")
                          : err.is_object()   ? err["error"].get<std::string>()
                                              : std::string("no errors"));
                continue;
            }
            for (auto it = mean.begin(); it != mean.end(); ++it)
                it.value() =
                    it.value().get<double>() + err[it.key()].get<double>() / double(s.draws);
        }
        per_ref.push_back(mean);
    }
    if (e.state == "failed") return;
    e.objective = objective_of(per_ref, st.terms);
    e.overall = objective_of(per_ref, {"q", "ev"});
    for (const char* t : {"q", "ev", "q_end", "q_start"}) {
        double ss = 0;
        for (const json& p : per_ref)
            ss += std::pow(p[t].get<double>(), 2) / double(per_ref.size());
        e.errors[t] = std::sqrt(ss);
    }
}

/// Each parameter's spread over its stage's accepted set: the evaluations whose objective is
/// within `accept` (a fraction) of the stage's best. A spread over most of the range says the
/// curves do not pin the parameter (not identifiable from them); fewer than three accepted
/// points say too little to tell.
json uncertainty_of(const Setup& s, const std::vector<Eval>& evals, std::size_t si) {
    const Stage& st = s.stages[si];
    const Eval* best = nullptr;
    for (const Eval& e : evals)
        if (e.stage == si && e.state == "done" && (!best || e.objective < best->objective))
            best = &e;
    json out = json::object();
    if (!best) return out;
    std::vector<const Eval*> accepted;
    for (const Eval& e : evals)
        if (e.stage == si && e.state == "done" && e.objective <= best->objective * (1 + s.accept))
            accepted.push_back(&e);
    for (std::size_t k : st.params) {
        const Parameter& p = s.params[k];
        double lo = best->x[k], hi = best->x[k];
        for (const Eval* e : accepted) {
            lo = std::min(lo, e->x[k]);
            hi = std::max(hi, e->x[k]);
        }
        const double fraction = (hi - lo) / (p.hi - p.lo);
        json u = {{"stage", st.name},
                  {"value", best->x[k]},
                  {"accepted_min", lo},
                  {"accepted_max", hi},
                  {"plus_minus", 0.5 * (hi - lo)},
                  {"accepted", accepted.size()},
                  {"fraction_of_range", fraction}};
        if (accepted.size() < 3) {
            u["identifiable"] = nullptr;
            u["note"] = "fewer than 3 evaluations within " +
                        std::to_string(int(std::round(100 * s.accept))) +
                        " % of the best objective: too few to tell";
        } else {
            u["identifiable"] = fraction < 0.25;
            if (fraction >= 0.25)
                u["note"] = "objective within its acceptance over " +
                            std::to_string(int(std::round(100 * fraction))) +
                            " % of the range: not identifiable from these curves";
        }
        out[p.name] = u;
    }
    return out;
}

json report_of(const Setup& s, const std::vector<Eval>& evals, const std::vector<double>& best_x,
               bool finished) {
    json columns = {"eval", "stage", "optimiser", "state"};
    for (const Parameter& p : s.params) columns.push_back(p.name);
    for (const char* c :
         {"objective", "overall", "q", "ev", "q_end", "q_start", "job_s", "ended_s"})
        columns.push_back(c);
    json rows = json::array(), list = json::array(), progress = json::array();
    json batches = json::array();
    double best_stage = INFINITY, best_overall = INFINITY;
    std::size_t stage = 0;
    const Eval* best_eval = nullptr;
    for (const Eval& e : evals) {
        if (e.stage != stage) best_stage = INFINITY;
        stage = e.stage;
        best_stage = std::min(best_stage, e.objective);
        best_overall = std::min(best_overall, e.overall);
        if (e.state == "done" &&
            (!best_eval || e.stage > best_eval->stage ||
             (e.stage == best_eval->stage && e.objective < best_eval->objective)))
            best_eval = &e;
        json row = {e.index, s.stages[e.stage].name, e.optimiser, e.state};
        json params = json::object();
        for (std::size_t k = 0; k < s.params.size(); ++k) {
            row.push_back(e.x[k]);
            params[s.params[k].name] = e.x[k];
        }
        row.push_back(e.objective);
        row.push_back(e.overall);
        for (const char* t : {"q", "ev", "q_end", "q_start"})
            row.push_back(e.errors.contains(t) ? e.errors[t] : json(nullptr));
        row.push_back(e.job_s);
        row.push_back(e.ended_s);
        rows.push_back(row);
        if (batches.empty() || batches.back()["batch"] != e.batch)
            batches.push_back({{"batch", e.batch},
                               {"stage", s.stages[e.stage].name},
                               {"evaluations", 0},
                               {"jobs", 0},
                               {"job_s", 0.0},
                               {"ended_s", 0.0}});
        json& b = batches.back();
        b["evaluations"] = b["evaluations"].get<int>() + 1;
        b["jobs"] = b["jobs"].get<std::size_t>() + e.jobs.size();
        b["job_s"] = b["job_s"].get<double>() + e.job_s;
        b["ended_s"] = std::max(b["ended_s"].get<double>(), e.ended_s);
        b["best_overall"] = best_overall;
        list.push_back({{"eval", e.index},
                        {"batch", e.batch},
                        {"stage", s.stages[e.stage].name},
                        {"optimiser", e.optimiser},
                        {"state", e.state},
                        {"parameters", params},
                        {"objective", e.objective},
                        {"overall", e.overall},
                        {"errors", e.errors},
                        {"jobs", e.jobs},
                        {"job_s", e.job_s},
                        {"ended_s", e.ended_s},
                        {"note", e.note}});
        progress.push_back({e.index, e.objective, best_stage, e.overall, best_overall, e.ended_s});
    }
    // The parameters of the evaluation the report names as best (its eval and objective), not
    // the point the running stage started from: the two differ until the stage ends.
    const std::vector<double>& best_at = best_eval ? best_eval->x : best_x;
    json best = json::object();
    for (std::size_t k = 0; k < s.params.size(); ++k) best[s.params[k].name] = best_at[k];
    json uncertainty = json::object();
    for (std::size_t si = 0; si < s.stages.size(); ++si)
        uncertainty.update(uncertainty_of(s, evals, si));
    json stages = json::array();
    for (const Stage& st : s.stages) {
        json names = json::array();
        for (std::size_t k : st.params) names.push_back(s.params[k].name);
        stages.push_back({{"name", st.name},
                          {"parameters", names},
                          {"terms", st.terms},
                          {"budget", st.budget},
                          {"pass", st.pass},
                          {"constant_mu", st.constant_mu > 0 ? json(st.constant_mu) : json()}});
    }
    json fitted = json::array();
    if (best_eval)
        for (std::size_t r = 0; r < s.refs.size(); ++r) {
            json ids = json::array();
            for (long long d = 0; d < s.draws; ++d)
                ids.push_back(best_eval->jobs[r * std::size_t(s.draws) + std::size_t(d)]);
            fitted.push_back({{"reference", s.refs[r].id},
                              {"state", s.refs[r].state},
                              {"p0_kPa", s.refs[r].p0_kPa},
                              {"jobs", ids}});
        }
    json report = {
        {"finished", finished},
        {"evaluations_run", evals.size()},
        {"budget", s.budget},
        {"method", "NLopt " + s.method + ", " + std::to_string(s.batch) +
                       " optimiser(s) per stage in parallel"},
        {"stages", stages},
        // A batch is one round of the live optimisers, its jobs queued together: the search's
        // pace in wall time (ended_s: its last evaluation's end, from the campaign's creation).
        {"batches", batches},
        {"best",
         {{"parameters", best},
          {"eval", best_eval ? json(best_eval->index) : json(nullptr)},
          {"objective", best_eval ? json(best_eval->objective) : json(nullptr)},
          {"overall", best_eval ? json(best_eval->overall) : json(nullptr)},
          {"uncertainty", uncertainty}}},
        {"fitted", fitted},
        {"evaluations", list},
        {"progress",
         {{"columns", {"eval", "objective", "best_in_stage", "overall", "best_overall", "ended_s"}},
          {"rows", progress}}}};
    return {{"calibration", report}, {"table", {{"columns", columns}, {"rows", rows}}}};
}

} // namespace

AdaptiveState replay_calibration(const CampaignPlan& plan, const std::vector<CampaignRun>& runs,
                                 const ErrorsOf& errors_of) {
    const Setup s = read_setup(plan.canonical);
    AdaptiveState out;
    std::vector<Eval> evals;
    std::vector<double> best_x;
    for (const Parameter& p : s.params) best_x.push_back(p.start);
    std::size_t offset = 0, batches_run = 0;
    bool stop = false;
    for (std::size_t si = 0; si < s.stages.size() && !stop; ++si) {
        const Stage& st = s.stages[si];
        const std::size_t m = std::size_t(std::min(s.batch, st.budget));
        std::vector<Optimiser> opts(m);
        for (std::size_t k = 0; k < m; ++k) {
            opts[k].start = start_of(s, st, best_x, k);
            opts[k].budget = st.budget / (long long)m + ((long long)k < st.budget % (long long)m);
        }
        std::vector<Eval> stage_evals;
        while (!stop) {
            std::vector<Eval> round;
            for (std::size_t k = 0; k < m; ++k) {
                if (opts[k].finished) continue;
                if (auto sub = ask(opts[k], s, st, best_x, stage_evals)) {
                    Eval e;
                    e.stage = si;
                    e.optimiser = k;
                    e.batch = batches_run;
                    e.index = evals.size() + round.size();
                    e.x = full_x(best_x, st.params, *sub);
                    e.note = infeasible(s, e.x);
                    if (!e.note.empty()) {
                        e.state = "infeasible";
                        e.objective = e.overall = penalty;
                    }
                    round.push_back(std::move(e));
                    opts[k].history.emplace_back(*sub, NAN); // value set below
                }
            }
            if (round.empty()) break;
            std::vector<PlannedJob> batch;
            std::vector<std::size_t> first(round.size());
            for (std::size_t q = 0; q < round.size(); ++q) {
                first[q] = offset + batch.size();
                if (round[q].state == "infeasible") continue;
                for (std::size_t r = 0; r < s.refs.size(); ++r)
                    for (long long d = 0; d < s.draws; ++d)
                        batch.push_back({evaluation_job(s, st, round[q].x, r, d, round[q].index),
                                         std::nullopt,
                                         {{"eval", round[q].index},
                                          {"stage", st.name},
                                          {"optimiser", round[q].optimiser},
                                          {"reference", s.refs[r].id},
                                          {"state", s.refs[r].state},
                                          {"p0_kPa", s.refs[r].p0_kPa},
                                          {"draw", d}}});
            }
            if (!batch.empty() && runs.size() == offset) {
                out.next = std::move(batch);
                stop = true;
                break;
            }
            if (runs.size() < offset + batch.size()) {
                out.problem = "the store holds part of a batch (evaluation " +
                              std::to_string(round.front().index) + " on)";
                stop = true;
                break;
            }
            if (take_stored_batch(out, runs, offset, batch)) {
                stop = true;
                break;
            }
            for (std::size_t q = 0; q < round.size(); ++q) {
                Eval& e = round[q];
                if (e.state != "infeasible") score(e, s, st, runs, first[q], out.jobs, errors_of);
                // the optimiser's last history entry is this request's
                opts[e.optimiser].history.back().second = e.objective;
                stage_evals.push_back(e);
                evals.push_back(e);
            }
            offset += batch.size();
            ++batches_run;
        }
        if (stop) break;
        // The next stages keep this stage's best (section 4.2: each step fixes what it fitted).
        const Eval* best = nullptr;
        for (const Eval& e : stage_evals)
            if (!best || e.objective < best->objective) best = &e;
        if (best) best_x = best->x;
    }
    out.finished = !stop;
    if (out.finished && offset < runs.size())
        out.problem = "the store holds jobs beyond the calibration's end";
    out.report = report_of(s, evals, best_x, out.finished);
    return out;
}

} // namespace vsl::jobs
