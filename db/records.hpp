#pragma once
// Plain row types of the store. Timestamps are Unix epoch milliseconds (UTC); *_json fields
// hold JSON text (the store writes it canonical: compact, keys sorted).

#include "db/blob.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace vsl::db {

/// Column-major numeric data: data[c][r] is row r of column c; all columns have equal length.
using Columns = std::vector<std::vector<double>>;

/// Throws std::invalid_argument unless there is one vector per name, all of equal length, and
/// the names are non-empty and distinct. Returns the number of rows.
std::size_t check_columns(const std::vector<std::string>& names, const Columns& data);

enum class JobState { queued, running, done, failed, cancelled };

/// "queued", "running", ... as stored.
std::string_view to_string(JobState state);
/// Inverse of to_string; throws std::invalid_argument for an unknown name.
JobState job_state_from_string(std::string_view name);

struct NewJob {
    std::string kind{};
    std::string spec_json = "{}";
    std::int64_t priority = 0; ///< higher runs first
    std::optional<std::int64_t> campaign_id{};
    /// Not claimed before this job is done; failed when that job fails or is cancelled.
    std::optional<std::int64_t> depends_on{};
    std::string executor = "local"; ///< "local" or "slurm": who runs it
    /// spec_json is canonical_json's text already: insert_job stores it as it is, instead of
    /// parsing and dumping it again while it holds the write lock
    bool spec_canonical = false;
};

struct JobRow {
    std::int64_t id = 0;
    std::string kind{};
    std::string spec_json{};
    JobState state = JobState::queued;
    double progress = 0;           ///< 0..1
    std::optional<double> eta_s{}; ///< estimated seconds left
    std::string stage{};           ///< free text from the runner
    std::int64_t priority = 0;
    std::int64_t attempts = 0; ///< times claimed
    std::optional<std::string> worker{};
    std::optional<std::int64_t> campaign_id{};
    std::int64_t created_ms = 0;
    std::optional<std::int64_t> started_ms{}; ///< last claim
    std::optional<std::int64_t> finished_ms{};
    std::int64_t updated_ms = 0;
    std::optional<std::string> error{};
    bool cancel_requested = false;
    bool has_checkpoint = false; ///< load it with Store::load_checkpoint
    std::optional<std::int64_t> depends_on{};
    std::string executor = "local";           ///< "local" or "slurm"
    std::optional<std::string> external_id{}; ///< its id in the executor (Slurm: "4711_3")
    std::int64_t snapshots = 0; ///< stored snapshots of its test (Store::list_snapshots)
    bool has_sample = false;    ///< it made a sample (Store::samples_of_job)
};

/// Selects jobs for Store::list_jobs / count_jobs; empty or unset fields match everything.
struct JobFilter {
    std::vector<JobState> states{};
    std::optional<std::string> kind{};
    std::optional<std::int64_t> campaign_id{};
    std::optional<std::string> executor{};
    std::int64_t offset = 0;
    std::int64_t limit = -1;   ///< negative: no limit
    bool newest_first = false; ///< order by id descending instead of ascending
};

struct NewSample {
    std::optional<std::int64_t> job_id{}; ///< the job that made it
    std::string name{};
    std::string metadata_json = "{}";
    Blob packing{};
};

struct SampleRow {
    std::int64_t id = 0;
    std::optional<std::int64_t> job_id{};
    std::string name{};
    std::int64_t created_ms = 0;
    std::string metadata_json{};
    Blob packing{};
};

/// A state of a test's sample to store (Store::put_snapshot); `data` is opaque to the store.
struct NewSnapshot {
    std::int64_t record = 0; ///< the row of the job's main series it was taken at
    double axial_strain = 0;
    double time_s = 0; ///< s since the loading started
    bool end = false;  ///< the test's last state
    std::span<const std::uint8_t> data{};
};

struct SnapshotInfo {
    std::int64_t record = 0;
    double axial_strain = 0;
    double time_s = 0;
    bool end = false;
    std::int64_t bytes = 0;
    std::int64_t created_ms = 0;
};

struct SnapshotRow {
    SnapshotInfo info{};
    Blob data{};
};

/// One named series of a job to write (see Store::write_series).
struct SeriesWrite {
    std::string name{};
    std::vector<std::string> columns{};
    Columns data{};
};

struct SeriesInfo {
    std::string name{};
    std::vector<std::string> columns{};
    std::int64_t rows = 0;
};

/// Result of Store::read_series: the requested columns, in the requested order.
struct SeriesData {
    std::vector<std::string> columns{};
    Columns data{};
};

/// Everything a finished job leaves behind, written at once by Store::finish_job.
struct JobResult {
    std::string summary_json = "{}";
    std::vector<SeriesWrite> series{};
    std::optional<NewSample> sample{}; ///< its job_id defaults to the job
    /// The stage the job last reported (empty: the stored one stands): progress is written at
    /// most once a second, so a short job's last stage would otherwise be lost.
    std::string final_stage{};
};

struct NewCampaign {
    std::string kind{};
    std::string spec_json = "{}";
    std::string state = "open"; ///< free text, the jobs layer's vocabulary
};

struct CampaignRow {
    std::int64_t id = 0;
    std::string kind{};
    std::string spec_json{};
    std::string state{};
    std::int64_t created_ms = 0;
    std::int64_t updated_ms = 0;
    std::optional<std::string> summary_json{};
};

struct NewReference {
    std::string name{}; ///< unique
    std::vector<std::string> columns{};
    std::string units_json = "{}"; ///< e.g. {"axial_strain": "-", "q": "kPa"}
    Columns data{};
};

/// The first answer to a request with an Idempotency-Key.
struct StoredAnswer {
    std::string request; ///< fingerprint of the request's body and query
    int status = 0;
    std::string response; ///< the body
    std::optional<std::string> location{};
};

struct ReferenceInfo {
    std::int64_t id = 0;
    std::string name{};
    std::vector<std::string> columns{};
    std::string units_json{};
    std::int64_t rows = 0;
    std::int64_t created_ms = 0;
};

struct ReferenceRow {
    ReferenceInfo info{};
    Columns data{};
};

} // namespace vsl::db
