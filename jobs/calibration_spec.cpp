// A calibration's spec: the references, the initial states, the parameters with their bounds,
// the budget; every problem named by its field before anything is queued.
#include "jobs/calibration.hpp"
#include "jobs/spec.hpp"

#include <algorithm>
#include <cmath>

namespace vsl::jobs::calibration {

namespace {

using nlohmann::json;

/// Default bounds: wide around Table 1 (mu_min 0.35, mu_max 1.22, eta_r 0.25) and the adhesions
/// of Fig. 5; a user narrows them with what is known of the soil.
std::optional<std::array<double, 2>> default_bounds(const std::string& name) {
    if (name == "mu_min") return std::array<double, 2>{0.05, 1.0};
    if (name == "mu_max") return std::array<double, 2>{0.3, 3.0};
    if (name == "eta_r") return std::array<double, 2>{0.02, 1.0};
    if (name.size() > 7 && name.rfind("states.", 0) == 0) {
        if (name.size() > 13 && name.compare(name.size() - 13, 13, ".adhesion_kPa") == 0)
            return std::array<double, 2>{0.0, 10000.0};
        if (name.size() > 16 && name.compare(name.size() - 16, 16, ".target_porosity") == 0)
            return std::array<double, 2>{0.3, 0.5};
    }
    return std::nullopt;
}

/// The state and the generation field a "states.NAME.FIELD" parameter names.
std::pair<std::string, std::string> state_field(const std::string& name) {
    const std::size_t dot = name.rfind('.');
    return {name.substr(7, dot - 7), name.substr(dot + 1)};
}

/// The value a parameter has in the spec as given (its start when none is set).
std::optional<double> spec_value(const json& states, const json& contact, const std::string& n) {
    if (n.rfind("states.", 0) == 0) {
        const auto [state, field] = state_field(n);
        const json& g = states.value(state, json::object());
        if (g.is_object() && g.contains(field) && g[field].is_number())
            return g[field].get<double>();
        return std::nullopt;
    }
    if (contact.is_object() && contact.contains(n) && contact[n].is_number())
        return contact[n].get<double>();
    return std::nullopt;
}

} // namespace

json read_parameters(SpecReader& r, const json& states, const json& contact,
                     std::vector<Problem>& problems) {
    json names = json::object();
    if (r.has("parameters")) {
        names = r.raw("parameters");
        if (!names.is_object() || names.empty()) {
            r.problem("parameters", "must map each parameter to {\"min\", \"max\"[, \"start\"]}");
            return json::object();
        }
    } else {
        for (const char* p : {"mu_min", "mu_max", "eta_r"}) names[p] = json::object();
        for (auto it = states.begin(); it != states.end(); ++it)
            names["states." + it.key() + ".adhesion_kPa"] = json::object();
    }
    json out = json::object();
    for (auto it = names.begin(); it != names.end(); ++it) {
        const std::string field = r.field("parameters." + it.key());
        const auto def = default_bounds(it.key());
        if (!def) {
            r.problem("parameters." + it.key(),
                      "is not a parameter: mu_min, mu_max, eta_r, states.NAME.adhesion_kPa or "
                      "states.NAME.target_porosity");
            continue;
        }
        if (it.key().rfind("states.", 0) == 0 && !states.contains(state_field(it.key()).first)) {
            r.problem("parameters." + it.key(), "names a state that is not in states");
            continue;
        }
        std::vector<Problem> own;
        SpecReader p(it.value(), field, own);
        const double lo = p.number("min", (*def)[0], 0, 1e9);
        const double hi = p.number("max", (*def)[1], 0, 1e9);
        if (own.empty() && !(lo < hi))
            p.problem("min", "must be below max (the bounds cross: min " + json(lo).dump() +
                                 ", max " + json(hi).dump() + ")");
        const double mid = 0.5 * (lo + hi);
        const double given = spec_value(states, contact, it.key()).value_or(mid);
        const double start = p.number("start", std::clamp(given, lo, hi), lo, hi);
        p.finish();
        for (auto& e : own) problems.push_back(e);
        if (own.empty()) out[it.key()] = {{"min", lo}, {"max", hi}, {"start", start}};
    }
    if (out.contains("mu_min") && out.contains("mu_max") &&
        out["mu_min"]["min"].get<double>() > out["mu_max"]["max"].get<double>())
        r.problem("parameters.mu_min", "lies wholly above parameters.mu_max (Eq. 4 needs "
                                       "mu_min <= mu_max)");
    return out;
}

json read_references(SpecReader& r, const json& states, std::vector<Problem>& problems) {
    const json& v = r.raw("references");
    json out = json::array();
    if (!v.is_array() || v.empty() || v.size() > 50) {
        r.problem("references", "must list 1 to 50 {\"id\": stored reference, \"state\": a key of "
                                "states, \"p0_kPa\": its confining pressure}");
        return out;
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
        std::vector<Problem> own;
        SpecReader e(v[i], "references[" + std::to_string(i) + "]", own);
        const long long id = e.required_integer("id", 1, 1LL << 62);
        const double p0 = e.required_number("p0_kPa", 0, 1e6, true);
        const std::string state = e.optional_string("state").value_or("");
        if (!states.contains(state))
            e.problem("state",
                      "must be one of the keys of states (each reference's initial state)");
        e.finish();
        for (auto& p : own) problems.push_back(p);
        if (own.empty()) out.push_back({{"id", id}, {"state", state}, {"p0_kPa", p0}});
    }
    return out;
}

Setup read_setup(const json& c) {
    Setup s;
    s.label = c.value("name", std::string("calibration"));
    for (const json& r : c["references"]) s.refs.push_back({r["id"], r["state"], r["p0_kPa"]});
    s.states = c["states"];
    s.test = c["test"];
    s.contact = c["contact"];
    for (auto it = c["parameters"].begin(); it != c["parameters"].end(); ++it)
        s.params.push_back({it.key(), it.value()["min"], it.value()["max"], it.value()["start"]});
    s.budget = c["budget"];
    s.batch = c["batch"];
    s.draws = c["draws"];
    s.method = c["method"];
    s.accept = c["accept"];
    s.resolution = c["resolution"];
    s.critical_state_mu = c["critical_state_mu"];
    // Section 4.2's order: eta_r on the residual (critical-state) strength, then mu_min, mu_max
    // on the peak and the dilatancy, then the connectivity (sigma_A) on the hardening stiffness;
    // "joint" fits every parameter at once on the whole curves.
    auto in = [&](const std::string& group, const Parameter& p) {
        if (group == "critical_state") return p.name == "eta_r";
        if (group == "peak_dilatancy") return p.name == "mu_min" || p.name == "mu_max";
        return p.name.rfind("states.", 0) == 0;
    };
    const bool staged = c["order"] == "staged";
    using Group = std::pair<std::string, std::vector<std::string>>;
    const std::vector<Group> groups = staged
                                          ? std::vector<Group>{{"critical_state", {"q_end"}},
                                                               {"peak_dilatancy", {"q", "ev"}},
                                                               {"connectivity", {"q_start", "ev"}}}
                                          : std::vector<Group>{{"joint", {"q", "ev"}}};
    // "It may be useful to loop over steps 2 to 4" (section 4.2): each pass after the first
    // starts from the last pass's best, with a smaller first step (calibration.cpp).
    const long long passes = c["passes"];
    for (long long pass = 1; pass <= passes; ++pass)
        for (const auto& [name, terms] : groups) {
            Stage st{pass == 1 ? name : name + "." + std::to_string(pass), {}, terms, 0, pass};
            for (std::size_t i = 0; i < s.params.size(); ++i)
                if (!staged || in(name, s.params[i])) st.params.push_back(i);
            // Step 1's constant mu only while mu_min and mu_max are still unfitted (pass 1).
            const bool fits_mu = std::any_of(s.params.begin(), s.params.end(), [](const auto& p) {
                return p.name == "mu_min" || p.name == "mu_max";
            });
            if (staged && name == "critical_state" && pass == 1 && fits_mu)
                st.constant_mu = s.critical_state_mu;
            if (!st.params.empty()) s.stages.push_back(st);
        }
    // The budget split by the stages' dimensions: a k-parameter search needs about k times the
    // evaluations of a 1-parameter one; every stage gets at least one.
    std::size_t dims = 0;
    for (const Stage& st : s.stages) dims += st.params.size();
    long long left = s.budget;
    for (std::size_t k = 0; k < s.stages.size(); ++k) {
        const long long share =
            k + 1 == s.stages.size()
                ? left
                : std::max(1LL,
                           (long long)std::floor(double(s.budget) *
                                                 double(s.stages[k].params.size()) / double(dims)));
        s.stages[k].budget =
            std::max(1LL, std::min(share, left - (long long)(s.stages.size() - k - 1)));
        left -= s.stages[k].budget;
    }
    return s;
}

std::string infeasible(const Setup& s, const std::vector<double>& x) {
    double mu_min = s.contact.value("mu_min", 0.35), mu_max = s.contact.value("mu_max", 1.22);
    for (std::size_t i = 0; i < s.params.size(); ++i) {
        if (s.params[i].name == "mu_min") mu_min = x[i];
        if (s.params[i].name == "mu_max") mu_max = x[i];
    }
    return mu_min > mu_max ? "mu_min above mu_max" : "";
}

json evaluation_job(const Setup& s, const Stage& st, const std::vector<double>& x, std::size_t r,
                    long long draw, std::size_t eval) {
    const Reference& ref = s.refs[r];
    json gen = s.states[ref.state];
    json contact = s.contact;
    for (std::size_t i = 0; i < s.params.size(); ++i) {
        const std::string& n = s.params[i].name;
        if (n.rfind("states.", 0) == 0) {
            const auto [state, field] = state_field(n);
            if (state == ref.state) gen[field] = x[i];
        } else {
            contact[n] = x[i];
        }
    }
    gen["p0_kPa"] = ref.p0_kPa;
    gen["seed"] = gen.value("seed", 1LL) + draw; // common random numbers: same seeds every eval
    if (st.constant_mu > 0) contact["constant_mu"] = st.constant_mu;
    gen["contact"] = contact;
    json job = s.test;
    job["kind"] = "drained";
    job["sample"] = {{"generate", gen}};
    char p0[32];
    std::snprintf(p0, sizeof p0, "%g", ref.p0_kPa);
    job["name"] = s.label + ": eval " + std::to_string(eval) + ", ref " + std::to_string(ref.id) +
                  " (" + ref.state + ", " + p0 + " kPa), draw " + std::to_string(draw);
    return job;
}

} // namespace vsl::jobs::calibration

namespace vsl::jobs {

using nlohmann::json;

void plan_calibration(SpecReader& r, CampaignPlan& plan, std::vector<Problem>& problems) {
    const json& states = r.raw("states");
    bool states_ok = states.is_object() && !states.empty() && states.size() <= 10;
    if (!states_ok)
        r.problem("states", "must map 1 to 10 initial states (e.g. dense, loose) to their "
                            "generation (spheres, target_porosity, adhesion_kPa, ...)");
    for (auto it = states.begin(); states_ok && it != states.end(); ++it)
        if (!it.value().is_object()) {
            r.problem("states." + it.key(), "must be a generation spec (an object)");
            states_ok = false;
        }
    if (!states_ok) {
        // the other fields are checked once the states are: mark them read, not unknown
        for (const char* k :
             {"references", "test", "contact", "parameters", "budget", "batch", "draws", "method",
              "order", "passes", "critical_state_mu", "accept", "resolution"})
            r.raw(k);
        return;
    }
    const json contact = r.has("contact") ? r.raw("contact") : json::object();
    const json test = r.has("test") ? r.raw("test") : json::object();
    if (!contact.is_object()) r.problem("contact", "must be the kept contact fields (Ec_MPa, ...)");
    if (!test.is_object()) r.problem("test", "must be drained-test fields (axial_strain_max, ...)");
    for (const char* reserved : {"kind", "sample", "p0_kPa", "name", "contact"})
        if (test.is_object() && test.contains(reserved))
            r.problem(std::string("test.") + reserved, "is set by the calibration; remove it");
    const json refs = calibration::read_references(r, states, problems);
    const json params = calibration::read_parameters(r, states, contact, problems);
    const long long budget = r.required_integer("budget", 1, 10000);
    const long long batch = r.integer("batch", 2, 1, 64);
    const long long draws = r.integer("draws", 1, 1, 10);
    const std::string method =
        r.choice("method", "sbplx", {"sbplx", "bobyqa", "cobyla", "neldermead"});
    const std::string order = r.choice("order", "staged", {"staged", "joint"});
    // Two passes by default: a far start in mu biases the first pass's eta_r (the residual
    // strength depends on eta_r alone only "if mu is not too low"), the second corrects it.
    const long long passes = r.integer("passes", order == "staged" ? 2 : 1, 1, 5);
    const double critical_state_mu = r.number("critical_state_mu", 0.5, 0, 10);
    const double accept = r.number("accept", 0.1, 0, 1, true);
    const double resolution = r.number("resolution", 0.01, 0, 0.5, true);
    if (!problems.empty()) return;
    plan.canonical.update({{"references", refs},
                           {"states", states},
                           {"test", test},
                           {"contact", contact},
                           {"parameters", params},
                           {"budget", budget},
                           {"batch", batch},
                           {"draws", draws},
                           {"method", method},
                           {"order", order},
                           {"passes", passes},
                           {"critical_state_mu", critical_state_mu},
                           {"accept", accept},
                           {"resolution", resolution}});
    const calibration::Setup s = calibration::read_setup(plan.canonical);
    if (budget < (long long)s.stages.size())
        r.problem("budget", "must give each of the " + std::to_string(s.stages.size()) +
                                " stages at least one evaluation");
    // Every evaluation is this job with other parameter values: checked at both ends of the
    // bounds (mu_min <= mu_max aside, which an evaluation reports as infeasible).
    for (std::size_t r_i = 0; r_i < s.refs.size(); ++r_i) {
        std::vector<double> lo, hi, start;
        for (const auto& p : s.params) {
            lo.push_back(p.lo);
            hi.push_back(p.hi);
            start.push_back(p.start);
        }
        for (const auto* x : {&start, &lo, &hi})
            if (calibration::infeasible(s, *x).empty())
                check_campaign_job(
                    calibration::evaluation_job(s, s.stages.front(), *x, r_i, 0, 0),
                    "states." + s.refs[r_i].state + " / test / parameters: ", problems);
    }
    if (problems.empty()) plan.jobs = replay_calibration(plan, {}, nullptr).next;
}

} // namespace vsl::jobs
