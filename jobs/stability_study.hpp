#pragma once
// Numerical stability on stiff and extreme cases (the stability study): each case either runs
// with no NaN and its energy balance closed within tolerance, or stops early with an error that
// names the cause and the remedy. Never silent garbage.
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

} // namespace vsl::jobs
