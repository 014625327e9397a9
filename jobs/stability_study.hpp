#pragma once
// Numerical stability on stiff and extreme cases (the stability study): each case either runs
// with no NaN and its energy balance closed within tolerance, or stops early with an error that
// names the cause and the remedy. Never silent garbage.
#include "engine/stable_step.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace vsl::jobs {

struct StabilityCase {
    std::string name;
    std::string description;
    nlohmann::json spec;
    /// Empty: the case must run to the end with a closed energy balance. Otherwise the error
    /// message must contain this text (the named cause).
    std::string expected_error;
};

inline constexpr double stability_energy_tolerance = 0.02; ///< |balance error| / work

/// The cases; reduced = small samples and short paths for CI, full = 2000 spheres by hand.
std::vector<StabilityCase> stability_cases(bool reduced);

struct StabilityOutcome {
    std::string name;
    bool stable = false;     ///< ran to the end
    std::string error;       ///< the job's error when it stopped
    double energy_error = 0; ///< relative energy balance error of the test stage
    double wall_s = 0;
    bool as_expected = false; ///< the stated outcome held
};

StabilityOutcome run_stability_case(const StabilityCase& c);
nlohmann::json to_json(const StabilityOutcome& o);

/// The critical step of a case's sample against the largest fixed step that stays bounded
/// (engine/stable_step.hpp) under the case's drained loading, its contact law and numerics.
struct StepStudy {
    std::string name;
    bool bisected = false; ///< false: the sample could not be made (error says why)
    std::string error;
    double bounded_dt = 0; ///< s, the largest fixed step found bounded
    double unbounded_dt = 0;
    double estimate = 0;   ///< s, the smallest critical_time_step() along the reference run
    double default_dt = 0; ///< s, numerics.dt_safety x estimate
    int trials = 0;
    double linear_dt = 0;           ///< s, the network's linear limit at the start of the loading
    std::vector<StepTrial> history; ///< every trial of the bisection, the reference first
    double wall_s = 0;
    /// The stated bounds: estimate in [0.7, 1.0] and the default in [0.7, 0.95] of bounded_dt.
    bool within_bounds() const;
};

/// Table 1's dense and loose samples at 1000 and 10 000 spheres (the full study only).
std::vector<StabilityCase> step_cases(bool reduced);

StepStudy bisect_case_step(const StabilityCase& c, std::int64_t steps = 20000);
nlohmann::json to_json(const StepStudy& s);

} // namespace vsl::jobs
