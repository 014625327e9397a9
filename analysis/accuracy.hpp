#pragma once
// The errors of an accuracy study (jobs/campaign.hpp plans it): every run of a test against
// that test's reference run (its costliest settings), read against the scatter between seeds
// at the reference setting.
#include "jobs/campaign.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <vector>

namespace vsl::analysis {

/// A test run's curves against axial strain: q, and the second curve of its kind (eps_v for a
/// drained test, p' otherwise).
struct TestCurves {
    std::vector<double> eps1, q_kPa, eps_v, p_kPa;
};

/// {"table", "accuracy": {"tests": [{label, second, reference, scatter, runs, recommended}],
/// "plot": error against wall time}}. `curves[i]` is the i-th planned job's (empty unless done).
nlohmann::json summarise_accuracy(const jobs::CampaignPlan& plan,
                                  const std::vector<jobs::CampaignRun>& runs,
                                  const std::vector<std::optional<TestCurves>>& curves);

} // namespace vsl::analysis
