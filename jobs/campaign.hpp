#pragma once
// Campaigns: many jobs from one request, and what their results say together.
//
// A liquefaction curve (section 6.3, Fig. 15) is a sample generated once per seed, then one
// cyclic undrained test per amplitude q_cyc / (2 p0) on each; its summary is N_liq per run, the
// mean and spread per amplitude and the regression of the amplitude against log10 N. A sweep is
// a base spec and a table of overrides, one job per row (like yade-batch parameter tables). An
// accuracy study runs each test at its costliest settings (the reference), then with one setting
// at a time moved down its ladder toward cheaper, and at the reference with other seeds (the
// scatter an error is read against); analysis/accuracy.hpp measures the errors.
//
// plan_campaign() is pure: the same campaign spec always gives the same jobs in the same order,
// so the store keeps only the spec and its jobs (ascending ids in plan order), and the plan is
// derived again whenever the results are summarised.
#include "jobs/spec_reader.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vsl::jobs {

/// sample_target and calibration are adaptive: planned a batch at a time
/// (jobs/adaptive_campaign.hpp).
enum class CampaignKind { liquefaction_curve, sweep, accuracy_study, sample_target, calibration };

inline constexpr std::size_t max_campaign_jobs = 10000;

struct PlannedJob {
    nlohmann::json spec;                  ///< a valid job spec (sample.job set when queued)
    std::optional<std::size_t> sample_of; ///< index of the planned job that makes its sample
    nlohmann::json tags;                  ///< what this job varies: seed, amplitude, row ...
};

struct CampaignPlan {
    CampaignKind kind = CampaignKind::sweep;
    std::string name;
    std::string executor = "local";
    nlohmann::json canonical; ///< the campaign spec with its defaults filled in
    std::vector<PlannedJob> jobs;
};

/// Reads and checks a campaign spec, and every job it expands into; problems name the campaign
/// field (e.g. "amplitudes[2]", "rows[3].contact.mu_max").
/// With `schema`, the fields it reads are written there too (SpecReader::describe_into).
CampaignPlan plan_campaign(const nlohmann::json& spec, std::vector<Problem>& problems,
                           nlohmann::json* schema = nullptr);
/// The plan of a campaign's stored spec text (jobs/spec.hpp's parse_stored_spec for campaigns):
/// StoredSpecError when it is not JSON or no longer plans.
CampaignPlan plan_stored_campaign(std::string_view text);

std::string to_string(CampaignKind k);

/// One planned job as it stands in the store.
struct CampaignRun {
    std::int64_t job_id = 0;
    std::string state;      ///< queued, running, done, failed, cancelled
    nlohmann::json summary; ///< null until done
    std::optional<std::string> error;
    double wall_s = 0;               ///< from the last claim to the finish (done runs)
    double ended_s = 0;              ///< from the campaign's creation to the finish (ended runs)
    std::optional<std::string> name; ///< the stored spec's name (adaptive campaigns check it)
};

/// The campaign's result so far for a liquefaction curve or a sweep (an accuracy study needs the
/// curves: analysis/accuracy.hpp): {"table": {"columns", "rows"}}, and for a liquefaction curve
/// {"liquefaction": {"runs", "per_amplitude", "regression"}}. `runs` is in plan order (one per
/// planned job).
nlohmann::json summarise_campaign(const CampaignPlan& plan, const std::vector<CampaignRun>& runs);

/// Least squares fit of y = intercept + slope x.
struct LineFit {
    double slope = 0, intercept = 0, r2 = 0;
    std::size_t points = 0;
};
std::optional<LineFit> fit_line(const std::vector<double>& x, const std::vector<double>& y);

} // namespace vsl::jobs
