#pragma once
// A calibration's errors (jobs/calibration.cpp): one drained test's q(eps1) and eps_v(eps1)
// against a laboratory reference's, measured by compare_curves (the errors GET /api/compare
// gives), each RMS divided by the reference's range so that q and eps_v add up.
#include "analysis/accuracy.hpp"

#include <nlohmann/json.hpp>

namespace vsl::analysis {

/// The columns a calibration reads from a reference (and from a drained job's main series).
inline const std::vector<std::string> calibration_columns = {"eps1", "q_kPa", "eps_v"};

/// {"q", "ev"}: the whole curves; {"q_end"}: q over the last 30 % of the reference's eps1 (the
/// residual, critical-state strength of section 4.2 step 1); {"q_start"}: q over its first 30 %
/// (the hardening regime, step 4). Throws std::invalid_argument when they cannot be compared.
nlohmann::json calibration_errors(const TestCurves& sim, const TestCurves& ref);

/// The simulated and reference curves on the comparison's grid, `points` of them: {"eps1",
/// "q_kPa": {"sim", "ref"}, "eps_v": {"sim", "ref"}} (the report's fitted curves).
nlohmann::json fitted_curves(const TestCurves& sim, const TestCurves& ref, std::size_t points);

} // namespace vsl::analysis
