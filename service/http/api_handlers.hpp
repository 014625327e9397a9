#pragma once
// Inside the REST API (api.hpp): the route handlers, one group a file (api.cpp: health, kinds,
// the OpenAPI document, the page; api_jobs.cpp: jobs and samples; api_snapshot.cpp: a job's sample
// in 3D; api_campaigns.cpp; api_references.cpp: reference data and comparisons), and the request
// helpers they share (api_helpers.cpp). Only those files include it.
#include "db/store.hpp"
#include "service/http/api.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vsl::service {

namespace api_detail {

using nlohmann::json;

std::int64_t int_param(const Request& r, const std::string& key, std::int64_t def, std::int64_t lo,
                       std::int64_t hi);
bool bool_param(const Request& r, const std::string& key);
std::int64_t path_id(const Request& r, const std::string& key = "id");
json parse_json_text(const std::string& text);
/// The name a spec gives its job (null: none), so that lists need not fetch every spec.
json spec_name(const std::string& spec_json);
json job_json(const db::JobRow& j);
json reference_info_json(const db::ReferenceInfo& r);
bool wants_csv(const Request& r);
json body_json(const Request& r);
ApiError invalid_spec(const std::string& what, const std::vector<Problem>& problems);
db::CampaignRow require_campaign(db::Store& store, std::int64_t id);
db::JobRow require_job(db::Store& store, std::int64_t id);
void check_body_size(const Request& r, std::size_t limit);
/// Answers a request that carries an Idempotency-Key once: the first time `make` runs (with
/// its writes and the stored answer in one transaction on `store`), a retry with the same key
/// gets the first answer again (header Idempotent-Replayed: true), and the key on another
/// request a 422. Without the header, just `make`.
Response idempotent(db::Store& store, const Request& r, const std::string& route,
                    const std::function<Response()>& make);
/// Columns `wanted` must all be in `have`; ApiError naming `field` otherwise.
void check_columns(const std::vector<std::string>& have, const std::vector<std::string>& wanted,
                   const std::vector<std::string>& fields, const std::string& what);

} // namespace api_detail

struct Api::Handlers {
    const ApiOptions& options;
    StorePool& stores;
    db::GroupCommit& writes;
    const std::atomic<long long>& disk_full_since;

    // api.cpp
    Response health(const Request&) const;
    Response kinds(const Request&) const;
    /// ApiError naming `executor` unless this service runs that executor.
    void check_executor(const std::string& executor) const;
    Response openapi(const Request&) const;
    Response index(const Request&) const;

    // api_jobs.cpp
    Response submit_job(const Request& r) const;
    Response list_jobs(const Request& r) const;
    Response get_job(const Request& r) const;
    Response cancel_job(const Request& r) const;
    Response job_series(const Request& r) const;
    Response get_sample(const Request& r) const;

    // api_snapshot.cpp
    Response job_snapshot(const Request& r) const;
    Response job_snapshots(const Request& r) const;
    Response job_snapshot_at(const Request& r) const;
    Response job_fabric(const Request& r) const;

    // api_campaigns.cpp
    Response submit_campaign(const Request& r) const;
    Response list_campaigns(const Request& r) const;
    Response get_campaign(const Request& r) const;
    Response cancel_campaign_jobs(const Request& r) const;

    // api_references.cpp
    Response post_reference(const Request& r) const;
    Response list_references(const Request&) const;
    Response get_reference(const Request& r) const;
    Response delete_reference(const Request& r) const;
    Response compare(const Request& r) const;
};

} // namespace vsl::service
