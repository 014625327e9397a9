#pragma once
// Adaptive campaigns: kinds whose next jobs depend on the results of the last ones, so that
// they cannot be planned at once (jobs/campaign.hpp plans only their first batch).
//
// A sample_target campaign (section 4.1) searches the generation's n_t (and sigma_A) that give
// a wanted n0 (and z0 or zm0); a calibration (section 4.2) fits contact parameters to stored
// laboratory curves. Both run a batch of jobs at a time. Their state is never stored: it is
// replayed from the campaign's spec and its jobs' results, in id order, whenever it is needed
// (the service's driver, the view). Replay is deterministic (same spec, same results, same next
// batch), so a campaign resumes after a restart from what the store holds, and two drivers agree.
#include "jobs/campaign.hpp"

#include <functional>

namespace vsl::jobs {

/// Whether the kind is planned batch by batch (replay_campaign) rather than at once.
bool is_adaptive(CampaignKind k);

/// A calibration's curve errors for one finished job, computed by the caller (analysis/ owns the
/// comparison): {"q", "ev", "q_end", "q_start"} (each an RMS error over the reference's range)
/// or {"error": "why none"}. `job` is the replayed job, its tags name the reference.
using ErrorsOf = std::function<nlohmann::json(const CampaignRun& run, const PlannedJob& job)>;

struct AdaptiveState {
    std::vector<PlannedJob> jobs; ///< every job the replay matched to a stored one, in order
    std::vector<PlannedJob> next; ///< the next batch to queue (empty while one runs, or at the end)
    bool finished = false;        ///< nothing more to queue: the search ended
    bool waiting = false;         ///< a batch is still running
    std::string problem;          ///< non-empty: the stored jobs do not match the replay
    nlohmann::json report;        ///< the kind's report so far ("sample_target" / "calibration")
};

/// Replays an adaptive campaign over its runs (id order). Runs beyond the replay, or whose
/// names differ from the replayed jobs', set `problem`.
AdaptiveState replay_campaign(const CampaignPlan& plan, const std::vector<CampaignRun>& runs,
                              const ErrorsOf& errors_of);

// The kinds' planners (campaign.cpp dispatches to them): read and check the spec, fill
// plan.canonical and plan.jobs with the first batch.
void plan_sample_target(SpecReader& r, CampaignPlan& plan, std::vector<Problem>& problems);
void plan_calibration(SpecReader& r, CampaignPlan& plan, std::vector<Problem>& problems);

AdaptiveState replay_sample_target(const CampaignPlan& plan, const std::vector<CampaignRun>& runs);
AdaptiveState replay_calibration(const CampaignPlan& plan, const std::vector<CampaignRun>& runs,
                                 const ErrorsOf& errors_of);

/// Takes a replayed batch whose jobs are stored from `offset` on into s.jobs; answers whether
/// any of them is still queued or running (then s.waiting is set). The caller has checked that
/// the store holds the whole batch.
bool take_stored_batch(AdaptiveState& s, const std::vector<CampaignRun>& runs, std::size_t offset,
                       const std::vector<PlannedJob>& batch);

/// Validates one expanded job, reporting its problems under the campaign's field names
/// (`prefix` + the job's field), once each.
void check_campaign_job(const nlohmann::json& spec, const std::string& prefix,
                        std::vector<Problem>& problems);

} // namespace vsl::jobs
