// The campaign routes: submit (checked and queued with all its jobs), list, one, cancel.
#include "service/http/api_handlers.hpp"

#include "service/queue/campaigns.hpp"

namespace vsl::service {

using namespace api_detail;
using nlohmann::json;

Response Api::Handlers::submit_campaign(const Request& r) const {
    check_body_size(r, options.max_spec_bytes);
    const bool dry_run = bool_param(r, "dry_run");
    json spec = body_json(r);
    // One campaign request for a laptop and a cluster: without "executor" it runs where the
    // service runs its jobs by default (`vsl serve --executor`).
    if (spec.is_object()) {
        if (!spec.contains("executor")) spec["executor"] = options.default_executor;
        if (spec["executor"].is_string()) check_executor(spec["executor"].get<std::string>());
    }
    auto store = stores.acquire();
    const auto submit = [&] {
        std::vector<Problem> problems;
        const jobs::CampaignPlan plan = check_campaign(*store, spec, problems);
        if (!problems.empty()) throw invalid_spec("campaign", problems);
        if (dry_run)
            return json_response(200, {{"valid", true},
                                       {"kind", jobs::to_string(plan.kind)},
                                       {"jobs", plan.jobs.size()},
                                       {"spec", plan.canonical}});
        const QueuedCampaign q = queue_campaign(*store, plan);
        Response res = json_response(201, {{"id", q.id},
                                           {"kind", jobs::to_string(plan.kind)},
                                           {"state", "queued"},
                                           {"jobs", q.jobs},
                                           {"spec", plan.canonical}});
        res.headers["Location"] = "/api/campaigns/" + std::to_string(q.id);
        return res;
    };
    return dry_run ? submit() : idempotent(*store, r, "POST /api/campaigns", submit);
}

Response Api::Handlers::list_campaigns(const Request& r) const {
    const std::int64_t offset = int_param(r, "offset", 0, 0, INT64_MAX);
    const std::int64_t limit = int_param(r, "limit", 50, 1, 500);
    auto store = stores.acquire();
    json list = json::array();
    for (const db::CampaignRow& row : store->list_campaigns(offset, limit))
        list.push_back(campaign_view(*store, row, false));
    return json_response(200, {{"campaigns", list}, {"offset", offset}, {"limit", limit}});
}

Response Api::Handlers::get_campaign(const Request& r) const {
    auto store = stores.acquire();
    return json_response(200, campaign_view(*store, require_campaign(*store, path_id(r)), true));
}

Response Api::Handlers::cancel_campaign_jobs(const Request& r) const {
    const std::int64_t id = path_id(r);
    auto store = stores.acquire();
    require_campaign(*store, id);
    const std::int64_t asked = cancel_campaign(*store, id);
    return json_response(202, {{"id", id}, {"state", "cancelled"}, {"jobs_cancelled", asked}});
}

} // namespace vsl::service
