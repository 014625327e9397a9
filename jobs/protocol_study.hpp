#pragma once
// The protocol study of the paper's preparation (issue 20, docs/protocol.md): for the dense and
// the loose recipe of section 4.1, one choice the text leaves open changed at a time (the
// grading's reading, rolling resistance in the mu = 0 steps, step 3's friction, the adhesion
// ramp's speed, the generation's loading rate, the p0 the sample is made at), each drawn with
// several seeds. Every run makes its sample and loads it undrained to 5 % axial strain, so that
// the initial state (n0, connectivity, microstructure) and the loose sample's undrained
// response come from the same draw. It is a sweep campaign (jobs/campaign.hpp), whose table the
// summary below groups by recipe and variant.
#include <nlohmann/json.hpp>

namespace vsl::jobs {

/// The sweep campaign; reduced = 300 spheres, two variants and two draws per recipe, for CI.
/// cyclic: the loose recipe's variants in a cyclic undrained test at q_cyc / (2 p0) = 0.1
/// instead (N_liq), each draw made anew.
nlohmann::json protocol_study_spec(bool reduced, bool cyclic = false);

/// Per recipe and variant (`groups`): the number of draws that ran, and the mean and the spread
/// (sample standard deviation over the draws) of every measure (`measures`, in table order). `view`
/// is the campaign as served
/// (`table` with its columns and rows).
nlohmann::json summarise_protocol_study(const nlohmann::json& view);

} // namespace vsl::jobs
