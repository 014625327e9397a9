#pragma once
// A scene's job output against its baseline: flattened summary values and curves resampled on the
// baseline's grid, each checked against its tolerance. Also the other direction: a new baseline
// from an output (`vsl regress --update`).
#include "jobs/job_types.hpp"
#include "regress/regress_suite.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace vsl::regress {

/// The summary's leaves under dotted keys ("dilation_peak.q_kPa"); arrays are not compared.
std::map<std::string, nlohmann::json> flatten(const nlohmann::json& summary);

/// One compared quantity. Numbers carry diff and allowed; other values (bool, string, null,
/// absent) pass only when equal, and then diff and allowed are empty.
struct Check {
    std::string quantity; ///< a summary key, or "y(x=...)" of a curve point
    nlohmann::json baseline, now;
    bool in_baseline = true, in_now = true; ///< false: absent there (baseline or now is null)
    std::optional<double> diff, allowed;
    std::string note; ///< why a non-numeric check failed ("not in the baseline", ...)
    bool pass = true;
};

/// Every check of `now` against `expected`. Summary keys the baseline lacks but the rules
/// select fail as new quantities; a missing series or column fails the curve. Checks are in the
/// baseline's order: summary keys sorted, then curves point by point.
std::vector<Check> compare(const Baseline& expected, const jobs::JobOutput& now,
                           const Rules& rules);

/// A baseline from `out`. Quantities and curves that `previous` already has keep its tolerances
/// and its number of grid points; new ones take the rules'. Throws SuiteError when a curve's
/// series or column is missing or its x is not monotonic.
Baseline make_baseline(const std::string& kind, const jobs::JobOutput& out, const Rules& rules,
                       const Baseline* previous);

} // namespace vsl::regress
