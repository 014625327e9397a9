#pragma once
// The accuracy study of the paper's setups (issue 7): the dense and loose drained tests and the
// loose undrained test, each run at its costliest settings and with one setting at a time moved
// down a ladder (loading rate, time-step safety, sphere count, damping, density scaling), plus
// other seeds at the reference setting. It is an accuracy_study campaign (jobs/campaign.hpp).
#include <nlohmann/json.hpp>

namespace vsl::jobs {

/// The campaign spec; reduced = small samples and two rungs per ladder, for CI.
nlohmann::json accuracy_study_spec(bool reduced);

/// The cyclic test's study (`vsl study accuracy --cyclic`): Fig. 13-15's undrained cyclic test
/// on the loose sample at Table 1's n0, judged by N_liq, down the loading rate's ladder (the
/// one setting a cycle's damage depends on: docs/protocol.md). Full: 10 000 spheres, the
/// paper's scale, on four samples; reduced: 300 spheres, for CI.
nlohmann::json cyclic_accuracy_study_spec(bool reduced);

} // namespace vsl::jobs
