#pragma once
// vsl::db::Store: the typed API of the SQLite store. It stores and fetches; it knows no physics.

#include "db/connection.hpp"
#include "db/records.hpp"
#include "db/transaction.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace vsl::db {

/// One thread's handle on the store (wraps one Connection; see its threading note: one Store
/// per thread, any number of Stores per file). Opening migrates the schema to the latest
/// version.
///
/// Every write function is atomic. They all nest: to write several things all-or-nothing, open
/// `auto tx = store.transaction();`, call them, then `tx.commit()`; an exception before the
/// commit leaves the database as it was.
///
/// Errors: vsl::db::Error for SQLite failures (busy past the timeout, constraint violations
/// such as an unknown job id); std::invalid_argument for malformed arguments (invalid JSON,
/// columns of unequal length, unknown column names).
class Store {
  public:
    explicit Store(const std::string& path, const ConnectionOptions& options = {});
    explicit Store(Connection connection);

    Connection& connection() noexcept { return connection_; }
    /// An IMMEDIATE transaction (a savepoint if one is open) on this store's connection.
    Transaction transaction() { return Transaction(connection_); }
    int schema_version();
    /// PRAGMA integrity_check: "ok" for a sound database, otherwise the problems found.
    std::string integrity_check();

    // ---- jobs -----------------------------------------------------------------------------
    /// Queues a job (state queued); its spec is stored as canonical JSON. Returns its id.
    std::int64_t insert_job(const NewJob& job);
    std::optional<JobRow> get_job(std::int64_t id);
    std::vector<JobRow> list_jobs(const JobFilter& filter = {});
    /// Number of jobs matching the filter (offset and limit ignored).
    std::int64_t count_jobs(const JobFilter& filter = {});
    /// Number of jobs in each state (states without jobs: 0), in one statement that reads the
    /// jobs_queue index only: five count_jobs calls each read the whole table, specs and all
    /// (4 MB at 4000 jobs), again after every write, as a write discards the other
    /// connections' page caches.
    std::map<JobState, std::int64_t> count_jobs_by_state();

    /// Atomically takes the next queued job of the local executor (highest priority, then
    /// oldest, then lowest id; jobs with a cancel request are skipped): sets it running with this
    /// worker, started_ms now and attempts + 1. std::nullopt when none is queued. Safe from many
    /// processes. A job whose `depends_on` job is not done yet waits.
    std::optional<JobRow> claim_next_job(const std::string& worker);
    /// For a running job; false (nothing written) when the job is not running.
    bool update_progress(std::int64_t id, double fraction, std::optional<double> eta_s,
                         const std::string& stage);
    /// running -> done with progress 1, storing the summary. False (nothing written) when the
    /// job is not running (e.g. it was requeued or cancelled meanwhile).
    bool finish_job(std::int64_t id, const std::string& summary_json);
    /// Same, also writing the series and the sample, all in one transaction.
    bool finish_job(std::int64_t id, const JobResult& result);
    /// queued or running -> failed with the message. False when already finished. The queued
    /// jobs that wait for it (directly or not) fail too, naming it; so on cancel_job and on a
    /// request_cancel of a queued job.
    bool fail_job(std::int64_t id, const std::string& error);
    /// A queued job is cancelled at once; a running one gets cancel_requested set, for its
    /// worker to see (cancel_requested()) and stop with cancel_job(). Returns the state after
    /// the request, std::nullopt when the job is missing or already finished.
    std::optional<JobState> request_cancel(std::int64_t id);
    bool cancel_requested(std::int64_t id);
    /// queued or running -> cancelled. False when already finished.
    bool cancel_job(std::int64_t id);
    /// Sends the running jobs of a dead worker back to the queue (worker cleared; progress,
    /// stage, attempts, started_ms and the checkpoint kept, so the next claim can resume); one
    /// with a cancel request is cancelled instead. Returns the ids of the jobs changed,
    /// ascending.
    std::vector<std::int64_t> requeue_running_jobs_of(const std::string& worker);
    /// Same for every running job whose worker is not in `live_workers`.
    std::vector<std::int64_t> requeue_orphans(const std::vector<std::string>& live_workers);

    // For jobs run by an external executor (Slurm), which follows them from outside.
    /// Sets the job's id in its executor when it is handed to it (one more attempt), or clears
    /// it (std::nullopt) when it is to be handed over again. Any state.
    bool set_external_id(std::int64_t id, const std::optional<std::string>& external_id);
    /// The job whose external id this is.
    std::optional<JobRow> find_external(const std::string& external_id);
    /// queued -> running (started_ms now), or a running job's worker changed. False when the
    /// job is finished or nothing changed.
    bool start_external(std::int64_t id, const std::string& worker);
    /// running -> queued like requeue_running_jobs_of, for one job (cancelled instead when a
    /// cancel was requested). False when the job was not running.
    bool requeue_job(std::int64_t id);
    /// The free-text stage of a queued or running job (e.g. why it waits). False when unchanged
    /// or finished.
    bool set_stage(std::int64_t id, const std::string& stage);
    /// Stores (replaces) the job's checkpoint. False when the job does not exist.
    bool save_checkpoint(std::int64_t id, std::span<const std::uint8_t> data);
    std::optional<Blob> load_checkpoint(std::int64_t id);

    // ---- summaries (one JSON document per job) ---------------------------------------------
    void put_summary(std::int64_t job_id, const std::string& summary_json);
    std::optional<std::string> get_summary(std::int64_t job_id);

    // ---- samples ---------------------------------------------------------------------------
    std::int64_t insert_sample(const NewSample& sample);
    std::optional<SampleRow> get_sample(std::int64_t id);
    /// Ids of the samples a job made, ascending.
    std::vector<std::int64_t> samples_of_job(std::int64_t job_id);

    // ---- snapshots (states of a test's sample, by the row of its main series) ---------------
    /// Stores (replaces) the job's snapshot at its record. False (nothing written) when the job
    /// is not running: a late write after it ended, or an unknown job.
    bool put_snapshot(std::int64_t job_id, const NewSnapshot& snapshot);
    /// The job's snapshots without their data, by record.
    std::vector<SnapshotInfo> list_snapshots(std::int64_t job_id);
    std::optional<SnapshotRow> get_snapshot(std::int64_t job_id, std::int64_t record);

    // ---- series (named float64 tables of a job, stored column by column in chunks) ----------
    static constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();
    /// Rows per stored chunk of a column.
    static constexpr std::int64_t series_chunk_rows = 8192;

    /// Creates or replaces series `name` of the job. `data` is column-major, one vector per
    /// column name, all of equal length.
    void write_series(std::int64_t job_id, const std::string& name,
                      const std::vector<std::string>& columns, const Columns& data);
    /// Adds rows at the end of the series (created if missing); `columns` must equal the
    /// stored ones, in order.
    void append_series(std::int64_t job_id, const std::string& name,
                       const std::vector<std::string>& columns, const Columns& data);
    /// Rows begin, begin + stride, ... below min(end, rows) of the given columns (all when
    /// empty), in the order given. std::nullopt when the job has no such series.
    std::optional<SeriesData> read_series(std::int64_t job_id, const std::string& name,
                                          const std::vector<std::string>& columns = {},
                                          std::size_t begin = 0, std::size_t end = npos,
                                          std::size_t stride = 1);
    /// The job's series, by name.
    std::vector<SeriesInfo> series_info(std::int64_t job_id);

    // ---- campaigns -------------------------------------------------------------------------
    std::int64_t insert_campaign(const NewCampaign& campaign);
    std::optional<CampaignRow> get_campaign(std::int64_t id);
    /// By id ascending; list a campaign's jobs with list_jobs({.campaign_id = id}).
    std::vector<CampaignRow> list_campaigns(std::int64_t offset = 0, std::int64_t limit = -1);
    bool set_campaign_state(std::int64_t id, const std::string& state);
    bool set_campaign_summary(std::int64_t id, const std::string& summary_json);
    /// Deletes the campaign; its jobs stay, with campaign_id cleared.
    bool delete_campaign(std::int64_t id);

    // ---- reference data (measured curves) --------------------------------------------------
    std::int64_t insert_reference(const NewReference& reference);
    std::optional<ReferenceRow> get_reference(std::int64_t id);
    std::optional<ReferenceRow> find_reference(const std::string& name);
    /// All references (without their data), by name.
    std::vector<ReferenceInfo> list_references();
    bool delete_reference(std::int64_t id);

    // ---- idempotent requests ---------------------------------------------------------------
    /// The stored first answer of `key` on `route`.
    std::optional<StoredAnswer> find_answer(const std::string& route, const std::string& key);
    /// Stores it (in the caller's transaction, with what the request made).
    void put_answer(const std::string& route, const std::string& key, const StoredAnswer& answer);

  private:
    void fail_dependents(std::int64_t id, const std::string& why);

    std::int64_t create_series(std::int64_t job_id, const std::string& name,
                               const std::vector<std::string>& columns);
    void append_rows(std::int64_t series_id, std::int64_t chunk_rows, std::int64_t old_rows,
                     const Columns& data);
    std::optional<ReferenceRow> read_reference(std::optional<ReferenceInfo> info);

    Connection connection_;
};

} // namespace vsl::db
