#pragma once
// The accuracy study of the paper's setups (issue 7): the dense and loose drained tests and the
// loose undrained test, each run at its costliest settings and with one setting at a time moved
// down a ladder (loading rate, time-step safety, sphere count, damping, density scaling), plus
// other seeds at the reference setting. It is an accuracy_study campaign (jobs/campaign.hpp).
#include <nlohmann/json.hpp>

namespace vsl::jobs {

/// The campaign spec; reduced = small samples and two rungs per ladder, for CI.
nlohmann::json accuracy_study_spec(bool reduced);

} // namespace vsl::jobs
