#pragma once
// What the hand-written OpenAPI text (openapi.cpp) gets from the code, so that it cannot drift:
// the job and campaign spec schemas from the spec readers (jobs/spec_schema.hpp), the limits from
// their constants, and per route an operationId, its security and its 4xx answers.
#include <nlohmann/json.hpp>

namespace vsl::service {

void complete_contract(nlohmann::json& doc);

} // namespace vsl::service
