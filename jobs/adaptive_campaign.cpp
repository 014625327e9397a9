#include "jobs/adaptive_campaign.hpp"

#include "jobs/spec.hpp"

#include <set>

namespace vsl::jobs {

bool is_adaptive(CampaignKind k) {
    return k == CampaignKind::sample_target || k == CampaignKind::calibration;
}

AdaptiveState replay_campaign(const CampaignPlan& plan, const std::vector<CampaignRun>& runs,
                              const ErrorsOf& errors_of) {
    AdaptiveState s = plan.kind == CampaignKind::sample_target
                          ? replay_sample_target(plan, runs)
                          : replay_calibration(plan, runs, errors_of);
    // The replay names each job it expects; a stored job of another name is not this search's.
    for (std::size_t i = 0; i < s.jobs.size() && i < runs.size() && s.problem.empty(); ++i)
        if (runs[i].name && *runs[i].name != s.jobs[i].spec.value("name", ""))
            s.problem = "job " + std::to_string(runs[i].job_id) + " is '" + *runs[i].name +
                        "' where the replay expects '" + s.jobs[i].spec.value("name", "") + "'";
    return s;
}

bool take_stored_batch(AdaptiveState& s, const std::vector<CampaignRun>& runs, std::size_t offset,
                       const std::vector<PlannedJob>& batch) {
    bool open = false;
    for (std::size_t k = 0; k < batch.size(); ++k) {
        const CampaignRun& run = runs[offset + k];
        open = open || run.state == "queued" || run.state == "running";
        s.jobs.push_back(batch[k]);
    }
    s.waiting = s.waiting || open;
    return open;
}

void check_campaign_job(const nlohmann::json& spec, const std::string& prefix,
                        std::vector<Problem>& problems) {
    std::vector<Problem> own;
    parse_spec(spec, own);
    std::set<std::string> seen;
    for (const Problem& p : problems) seen.insert(p.field + "\n" + p.message);
    for (Problem& p : own) {
        p.field = prefix + p.field;
        if (seen.insert(p.field + "\n" + p.message).second) problems.push_back(std::move(p));
    }
}

} // namespace vsl::jobs
