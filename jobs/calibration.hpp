#pragma once
// A calibration campaign (section 4.2), shared between its spec reader (calibration_spec.cpp)
// and its search (calibration.cpp). The parameters are contact ones (mu_min, mu_max, eta_r of
// Eqs. 4 and 8) or a state's generation inputs (states.NAME.adhesion_kPa, .target_porosity:
// section 4.1's connectivity and density); Ec, alpha_t and alpha_r are kept, as in the paper.
#include "jobs/adaptive_campaign.hpp"

namespace vsl::jobs::calibration {

struct Parameter {
    std::string name; ///< "mu_min", "eta_r", "states.dense.adhesion_kPa", ...
    double lo = 0, hi = 0, start = 0;
};

struct Reference {
    std::int64_t id = 0; ///< a stored reference with eps1, q_kPa and eps_v columns
    std::string state;   ///< a key of states
    double p0_kPa = 0;
};

/// One stage of the staged procedure: its parameters (indices) and the error terms it fits.
struct Stage {
    std::string name;
    std::vector<std::size_t> params;
    std::vector<std::string> terms; ///< of "q", "ev", "q_end", "q_start"
    long long budget = 0;           ///< evaluations
    long long pass = 1;             ///< the loop over the stages it belongs to
    /// > 0: every contact has this constant mu in this stage (section 4.2 step 1: "fixed
    /// arbitrarily here to a constant value, as 0.5"), not Eq. 4's mu_min, mu_max.
    double constant_mu = 0;
};

struct Setup {
    std::string label;
    std::vector<Reference> refs;
    nlohmann::json states, test, contact;
    std::vector<Parameter> params;
    std::vector<Stage> stages;
    long long budget = 0, batch = 2, draws = 1;
    std::string method = "sbplx";
    double accept = 0.1, resolution = 0.01;
    double critical_state_mu = 0.5; ///< the first critical_state stage's constant mu; 0: Eq. 4
};

/// The spec's parameters with bounds and starts, and its references; problems named by field.
nlohmann::json read_parameters(SpecReader& r, const nlohmann::json& states,
                               const nlohmann::json& contact, std::vector<Problem>& problems);
nlohmann::json read_references(SpecReader& r, const nlohmann::json& states,
                               std::vector<Problem>& problems);

/// The setup of a canonical spec (checked when it was planned).
Setup read_setup(const nlohmann::json& canonical);

/// The drained test of reference `r` at the full parameter vector `x`, seed draw `draw`.
nlohmann::json evaluation_job(const Setup& s, const Stage& st, const std::vector<double>& x,
                              std::size_t r, long long draw, std::size_t eval);

/// Why `x` cannot run (mu_min above mu_max: Eq. 4 needs mu_min <= mu_max), or "".
std::string infeasible(const Setup& s, const std::vector<double>& x);

} // namespace vsl::jobs::calibration
