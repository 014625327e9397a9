#include "service/http/openapi_contract.hpp"

#include "analysis/reference_csv.hpp"
#include "jobs/json_text.hpp"
#include "jobs/spec.hpp"
#include "jobs/spec_schema.hpp"
#include "service/http/api.hpp"

#include <cctype>
#include <string>

namespace vsl::service {

namespace {

using nlohmann::json;

const json error_ref = {{"$ref", "#/components/responses/Error"}};

/// "get" "/api/jobs/{id}/series" -> "getJobsIdSeries".
std::string operation_id(const std::string& method, const std::string& path) {
    std::string id = method;
    bool upper = true;
    for (const char c : path.rfind("/api", 0) == 0 ? path.substr(4) : path) {
        if (!std::isalnum(static_cast<unsigned char>(c))) {
            upper = true;
            continue;
        }
        id += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
        upper = false;
    }
    return id == method ? method + "Page" : id;
}

/// {"JobSpec_drained": ..., ...} into components, and a oneOf over them as `name`.
void add_kinds(json& schemas, const std::string& name, const json& kinds,
               const std::string& description) {
    json one_of = json::array(), mapping = json::object();
    for (const auto& [kind, schema] : kinds.items()) {
        const std::string ref = "#/components/schemas/" + name + "_" + kind;
        schemas[name + "_" + kind] = schema;
        one_of.push_back({{"$ref", ref}});
        mapping[kind] = ref;
    }
    schemas[name] = {{"description", description},
                     {"oneOf", one_of},
                     {"discriminator", {{"propertyName", "kind"}, {"mapping", mapping}}}};
}

void add_answers(json& op, const std::string& method, const std::string& path) {
    auto& responses = op["responses"];
    const auto answer = [&](const char* status) {
        if (!responses.contains(status)) responses[status] = error_ref;
    };
    answer("403"); // a foreign Host on loopback, a foreign Origin on writes
    if (path.find('{') != std::string::npos) answer("404");
    if (op.contains("parameters")) answer("400");
    if (method == "get") {
        op["security"] = json::array(); // reads need no token
        return;
    }
    op["security"] = {{{"bearer", json::array()}}, {{"session", json::array()}}};
    answer("401");
    if (method != "post") return;
    for (const char* s : {"400", "413", "415"}) answer(s);
    if (path == "/api/jobs" || path == "/api/campaigns") {
        answer("422");
        op["parameters"].push_back(
            {{"name", "Idempotency-Key"},
             {"in", "header"},
             {"required", false},
             {"schema", {{"type", "string"}, {"minLength", 1}, {"maxLength", 200}}},
             {"description", "a retry with the same key gets the first answer again (header "
                             "Idempotent-Replayed: true), not a second job; the same key on "
                             "another request is a 422"}});
    }
}

} // namespace

void complete_contract(json& doc) {
    auto& components = doc["components"];
    components["securitySchemes"] = {
        {"bearer",
         {{"type", "http"},
          {"scheme", "bearer"},
          {"description", "the token in the file PATH.token beside the database; needed when "
                          "the service is bound beyond loopback (or run with --require-token)"}}},
        {"session",
         {{"type", "apiKey"},
          {"in", "cookie"},
          {"name", session_cookie},
          {"description", "set by opening the URL `vsl serve` prints (/?token=...)"}}}};
    auto& schemas = components["schemas"];
    add_kinds(schemas, "JobSpec", jobs::job_spec_schemas(),
              "A job spec: one of the kinds, each field with its range and default (written by "
              "the spec reader that validates it). A body is at most " +
                  std::to_string(jobs::max_json_depth) + " levels deep.");
    add_kinds(schemas, "CampaignSpec", jobs::campaign_spec_schemas(),
              "A campaign spec; its jobs are job specs (JobSpec).");
    for (auto& [path, item] : doc["paths"].items())
        for (auto& [method, op] : item.items()) {
            if (method == "parameters") continue; // the path's own, not an operation
            op["operationId"] = operation_id(method, path);
            add_answers(op, method, path);
        }
    auto& campaigns = doc["paths"]["/api/campaigns"]["post"]["requestBody"]["content"];
    campaigns["application/json"]["schema"] = {{"$ref", "#/components/schemas/CampaignSpec"}};
    auto& csv = doc["paths"]["/api/references"]["post"];
    csv["description"] = csv.value("description", "") + " At most " +
                         std::to_string(analysis::max_csv_columns) +
                         " columns of names and "
                         "units up to " +
                         std::to_string(analysis::max_csv_name_bytes) + " bytes, and " +
                         std::to_string(analysis::max_csv_rows) + " rows.";
    csv["requestBody"]["content"]["text/csv"]["schema"]["maxLength"] = 16 << 20;
}

} // namespace vsl::service
