#pragma once
// The JSON Schema of job and campaign specs (OpenAPI 3.0's dialect), written by the spec readers
// themselves: each kind's reader runs over example specs that take every branch (each sample
// source, each optional block) with SpecReader::describe_into, so that a field, its type, its
// range and its default are documented by the very call that validates it.
#include <nlohmann/json.hpp>

#include <string>

namespace vsl::jobs {

/// {"kind_name": schema, ...} of every job kind (jobs::job_kinds()).
nlohmann::json job_spec_schemas();
/// The same for the campaign kinds (liquefaction_curve, sweep, accuracy_study).
nlohmann::json campaign_spec_schemas();

} // namespace vsl::jobs
