#pragma once
// Adaptive campaigns (sample_target, calibration: jobs/adaptive_campaign.hpp) against the store.
// Their first batch is queued with the campaign (campaigns.cpp); the driver here queues each
// next batch when the last has ended, and stores the state and summary when the search ends.
// Nothing of the search is stored but the campaign's spec and its jobs: the driver replays it,
// so a campaign resumes after a restart, and cancelling it stops the driver from queuing more.
#include "db/store.hpp"
#include "jobs/adaptive_campaign.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace vsl::service {

/// What only the store knows: each reference of a calibration exists and has the columns it
/// reads (eps1, q_kPa, eps_v); problems name "references[i].id".
void check_adaptive_campaign(db::Store& store, const jobs::CampaignPlan& plan,
                             std::vector<jobs::Problem>& problems);

/// The replay of an adaptive campaign over its stored jobs (the report, the next batch).
jobs::AdaptiveState replay_stored(db::Store& store, const db::CampaignRow& row,
                                  const jobs::CampaignPlan& plan,
                                  const std::vector<db::JobRow>& rows);

/// One step of every open adaptive campaign: the next batch queued (one transaction, only if
/// no other driver queued it first), or the end stored. Returns how many campaigns advanced.
int advance_campaigns(db::Store& store);

/// The view's adaptive part: its state between batches ("running"), its report and table, and
/// a calibration's fitted curves.
/// `plan` is null in the list, which shows no results.
void adaptive_view(db::Store& store, const db::CampaignRow& row, const jobs::CampaignPlan* plan,
                   const std::vector<db::JobRow>& rows, nlohmann::json& view);

struct CampaignDriverOptions {
    std::string db_path;
    std::chrono::milliseconds poll{500};
};

/// A thread calling advance_campaigns every `poll` (the service and `vsl campaign` run one).
class CampaignDriver {
  public:
    explicit CampaignDriver(CampaignDriverOptions o) : options_(std::move(o)) {}
    ~CampaignDriver() { stop(); }
    void start();
    void stop();

  private:
    void loop();
    CampaignDriverOptions options_;
    std::thread thread_;
    std::mutex mutex_;
    std::condition_variable wake_;
    bool stopping_ = false;
};

} // namespace vsl::service
