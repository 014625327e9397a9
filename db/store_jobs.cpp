// Store: jobs and their checkpoints.
#include "db/store.hpp"

#include "db/clock.hpp"
#include "db/json_text.hpp"

#include <algorithm>
#include <stdexcept>

namespace vsl::db {

namespace {

constexpr const char* select_job_sql =
    "SELECT id, kind, spec, state, progress, eta_s, stage, priority, attempts, worker, "
    "campaign_id, created_ms, started_ms, finished_ms, updated_ms, error, cancel_requested, "
    "EXISTS (SELECT 1 FROM checkpoints WHERE checkpoints.job_id = jobs.id), depends_on, executor, "
    "external_id, (SELECT count(*) FROM snapshots WHERE snapshots.job_id = jobs.id), "
    "EXISTS (SELECT 1 FROM samples WHERE samples.job_id = jobs.id) FROM jobs ";

JobRow read_job(const Statement& st) {
    JobRow row;
    row.id = st.column<std::int64_t>(0);
    row.kind = st.column<std::string>(1);
    row.spec_json = st.column<std::string>(2);
    row.state = job_state_from_string(st.column<std::string>(3));
    row.progress = st.column<double>(4);
    row.eta_s = st.column<std::optional<double>>(5);
    row.stage = st.column<std::string>(6);
    row.priority = st.column<std::int64_t>(7);
    row.attempts = st.column<std::int64_t>(8);
    row.worker = st.column<std::optional<std::string>>(9);
    row.campaign_id = st.column<std::optional<std::int64_t>>(10);
    row.created_ms = st.column<std::int64_t>(11);
    row.started_ms = st.column<std::optional<std::int64_t>>(12);
    row.finished_ms = st.column<std::optional<std::int64_t>>(13);
    row.updated_ms = st.column<std::int64_t>(14);
    row.error = st.column<std::optional<std::string>>(15);
    row.cancel_requested = st.column<bool>(16);
    row.has_checkpoint = st.column<bool>(17);
    row.depends_on = st.column<std::optional<std::int64_t>>(18);
    row.executor = st.column<std::string>(19);
    row.external_id = st.column<std::optional<std::string>>(20);
    row.snapshots = st.column<std::int64_t>(21);
    row.has_sample = st.column<bool>(22);
    return row;
}

constexpr const char* filter_where_sql =
    "WHERE (?1 IS NULL OR state IN (SELECT value FROM json_each(?1))) "
    "AND (?2 IS NULL OR kind = ?2) AND (?3 IS NULL OR campaign_id = ?3) "
    "AND (?6 IS NULL OR executor = ?6) ";

void bind_filter(Statement& st, const JobFilter& filter) {
    if (!filter.states.empty()) {
        std::vector<std::string> names;
        for (JobState s : filter.states) names.emplace_back(to_string(s));
        st.bind(1, to_json_array(names));
    } else {
        st.bind_null(1);
    }
    st.bind(2, filter.kind);
    st.bind(3, filter.campaign_id);
    st.bind(6, filter.executor);
}

std::vector<std::int64_t> collect_ids(Statement& st) {
    std::vector<std::int64_t> ids;
    while (st.step()) ids.push_back(st.column<std::int64_t>(0));
    std::sort(ids.begin(), ids.end());
    return ids;
}

// A running job of a lost worker goes back to the queue, or is cancelled if that was asked.
constexpr const char* requeue_set_sql =
    "UPDATE jobs SET state = CASE WHEN cancel_requested = 1 THEN 'cancelled' ELSE 'queued' END, "
    "finished_ms = CASE WHEN cancel_requested = 1 THEN ?1 ELSE NULL END, "
    "worker = NULL, updated_ms = ?1 WHERE state = 'running' ";

// A job is claimable once the job it waits for (if any) is done.
constexpr const char* dependency_done_sql =
    "AND (queued.depends_on IS NULL OR "
    "(SELECT d.state FROM jobs d WHERE d.id = queued.depends_on) = 'done') ";

// Fails, in one statement, every queued job that waits (directly or through others) on a job
// that will never be done.
constexpr const char* fail_dependents_sql =
    "WITH RECURSIVE waiting (id) AS (SELECT id FROM jobs WHERE depends_on = ?1 "
    "UNION SELECT jobs.id FROM jobs JOIN waiting ON jobs.depends_on = waiting.id) "
    "UPDATE jobs SET state = 'failed', finished_ms = ?3, updated_ms = ?3, "
    "error = 'job ' || ?1 || ', which this job waits for, ' || ?2 "
    "WHERE id IN waiting AND state = 'queued'";

} // namespace

void Store::fail_dependents(std::int64_t id, const std::string& why) {
    connection_.cached(fail_dependents_sql)->bind_all(id, why, unix_now_ms()).run();
}

std::int64_t Store::insert_job(const NewJob& job) {
    auto st = connection_.cached(
        "INSERT INTO jobs (kind, spec, priority, campaign_id, depends_on, created_ms, updated_ms, "
        "executor) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?6, ?7) RETURNING id");
    st->bind_all(job.kind, job.spec_canonical ? job.spec_json : canonical_json(job.spec_json),
                 job.priority, job.campaign_id, job.depends_on, unix_now_ms(), job.executor);
    st->step();
    const auto id = st->column<std::int64_t>(0);
    st->run();
    return id;
}

std::optional<JobRow> Store::get_job(std::int64_t id) {
    auto st = connection_.cached(std::string(select_job_sql) + "WHERE id = ?1");
    st->bind(1, id);
    if (!st->step()) return std::nullopt;
    return read_job(*st);
}

std::vector<JobRow> Store::list_jobs(const JobFilter& filter) {
    auto st = connection_.cached(std::string(select_job_sql) + filter_where_sql +
                                 (filter.newest_first ? "ORDER BY id DESC " : "ORDER BY id ") +
                                 "LIMIT ?4 OFFSET ?5");
    bind_filter(*st, filter);
    st->bind(4, filter.limit < 0 ? std::int64_t{-1} : filter.limit);
    st->bind(5, std::max<std::int64_t>(filter.offset, 0));
    std::vector<JobRow> rows;
    while (st->step()) rows.push_back(read_job(*st));
    return rows;
}

std::int64_t Store::count_jobs(const JobFilter& filter) {
    auto st = connection_.cached(std::string("SELECT count(*) FROM jobs ") + filter_where_sql);
    bind_filter(*st, filter);
    st->step();
    return st->column<std::int64_t>(0);
}

std::map<JobState, std::int64_t> Store::count_jobs_by_state() {
    std::map<JobState, std::int64_t> counts;
    for (JobState s : {JobState::queued, JobState::running, JobState::done, JobState::failed,
                       JobState::cancelled})
        counts[s] = 0;
    auto st = connection_.cached("SELECT state, count(*) FROM jobs GROUP BY state");
    while (st->step())
        counts[job_state_from_string(st->column<std::string>(0))] = st->column<std::int64_t>(1);
    return counts;
}

std::optional<JobRow> Store::claim_next_job(const std::string& worker) {
    Transaction tx(connection_);
    std::optional<std::int64_t> id;
    {
        auto st = connection_.cached(
            "UPDATE jobs SET state = 'running', worker = ?1, started_ms = ?2, updated_ms = ?2, "
            "attempts = attempts + 1 WHERE id = (SELECT id FROM jobs queued WHERE executor = "
            "'local' AND state = 'queued' AND cancel_requested = 0 " +
            std::string(dependency_done_sql) +
            "ORDER BY priority DESC, created_ms, id LIMIT 1) RETURNING id");
        st->bind_all(worker, unix_now_ms());
        if (st->step()) id = st->column<std::int64_t>(0);
        st->run();
    }
    if (!id) return std::nullopt;
    auto row = get_job(*id);
    tx.commit();
    return row;
}

bool Store::update_progress(std::int64_t id, double fraction, std::optional<double> eta_s,
                            const std::string& stage) {
    if (!(fraction >= 0.0 && fraction <= 1.0)) {
        throw std::invalid_argument("progress must be in [0, 1]");
    }
    auto st = connection_.cached("UPDATE jobs SET progress = ?2, eta_s = ?3, stage = ?4, "
                                 "updated_ms = ?5 WHERE id = ?1 AND state = 'running'");
    st->bind_all(id, fraction, eta_s, stage, unix_now_ms()).run();
    return connection_.changes() > 0;
}

bool Store::finish_job(std::int64_t id, const std::string& summary_json) {
    const std::string summary = canonical_json(summary_json);
    Transaction tx(connection_);
    {
        auto st = connection_.cached(
            "UPDATE jobs SET state = 'done', progress = 1, eta_s = 0, finished_ms = ?2, "
            "updated_ms = ?2 WHERE id = ?1 AND state = 'running'");
        st->bind_all(id, unix_now_ms()).run();
        if (connection_.changes() == 0) return false;
    }
    put_summary(id, summary);
    tx.commit();
    return true;
}

bool Store::finish_job(std::int64_t id, const JobResult& result) {
    Transaction tx(connection_);
    if (!finish_job(id, result.summary_json)) return false;
    if (!result.final_stage.empty())
        connection_.cached("UPDATE jobs SET stage = ?2 WHERE id = ?1")
            ->bind_all(id, result.final_stage)
            .run();
    for (const SeriesWrite& s : result.series) write_series(id, s.name, s.columns, s.data);
    if (result.sample) {
        NewSample sample = *result.sample;
        if (!sample.job_id) sample.job_id = id;
        insert_sample(sample);
    }
    tx.commit();
    return true;
}

bool Store::fail_job(std::int64_t id, const std::string& error) {
    Transaction tx(connection_);
    auto st = connection_.cached(
        "UPDATE jobs SET state = 'failed', error = ?2, finished_ms = ?3, updated_ms = ?3 "
        "WHERE id = ?1 AND state IN ('queued', 'running')");
    st->bind_all(id, error, unix_now_ms()).run();
    if (connection_.changes() == 0) return false;
    fail_dependents(id, "failed: " + error);
    tx.commit();
    return true;
}

std::optional<JobState> Store::request_cancel(std::int64_t id) {
    auto st = connection_.cached(
        "UPDATE jobs SET state = CASE WHEN state = 'queued' THEN 'cancelled' ELSE state END, "
        "finished_ms = CASE WHEN state = 'queued' THEN ?2 ELSE finished_ms END, "
        "cancel_requested = 1, updated_ms = ?2 "
        "WHERE id = ?1 AND state IN ('queued', 'running') RETURNING state");
    st->bind_all(id, unix_now_ms());
    Transaction tx(connection_);
    std::optional<JobState> state;
    if (st->step()) state = job_state_from_string(st->column<std::string>(0));
    st->run();
    if (state == JobState::cancelled) fail_dependents(id, "was cancelled");
    tx.commit();
    return state;
}

bool Store::cancel_requested(std::int64_t id) {
    auto st = connection_.cached("SELECT cancel_requested FROM jobs WHERE id = ?1");
    st->bind(1, id);
    return st->step() && st->column<bool>(0);
}

bool Store::cancel_job(std::int64_t id) {
    Transaction tx(connection_);
    auto st =
        connection_.cached("UPDATE jobs SET state = 'cancelled', finished_ms = ?2, updated_ms = ?2 "
                           "WHERE id = ?1 AND state IN ('queued', 'running')");
    st->bind_all(id, unix_now_ms()).run();
    if (connection_.changes() == 0) return false;
    fail_dependents(id, "was cancelled");
    tx.commit();
    return true;
}

std::vector<std::int64_t> Store::requeue_running_jobs_of(const std::string& worker) {
    auto st = connection_.cached(std::string(requeue_set_sql) + "AND worker = ?2 RETURNING id");
    st->bind_all(unix_now_ms(), worker);
    return collect_ids(*st);
}

std::vector<std::int64_t> Store::requeue_orphans(const std::vector<std::string>& live_workers) {
    auto st = connection_.cached(
        std::string(requeue_set_sql) +
        "AND (worker IS NULL OR worker NOT IN (SELECT value FROM json_each(?2))) RETURNING id");
    st->bind_all(unix_now_ms(), to_json_array(live_workers));
    return collect_ids(*st);
}

bool Store::set_external_id(std::int64_t id, const std::optional<std::string>& external_id) {
    auto st = connection_.cached("UPDATE jobs SET external_id = ?2, updated_ms = ?3, "
                                 "attempts = attempts + (?2 IS NOT NULL) WHERE id = ?1");
    st->bind_all(id, external_id, unix_now_ms()).run();
    return connection_.changes() > 0;
}

std::optional<JobRow> Store::find_external(const std::string& external_id) {
    auto st = connection_.cached(std::string(select_job_sql) + "WHERE external_id = ?1 LIMIT 1");
    st->bind(1, external_id);
    if (!st->step()) return std::nullopt;
    return read_job(*st);
}

bool Store::start_external(std::int64_t id, const std::string& worker) {
    auto st = connection_.cached(
        "UPDATE jobs SET started_ms = CASE WHEN state = 'queued' THEN ?3 ELSE started_ms END, "
        "state = 'running', worker = ?2, updated_ms = ?3 "
        "WHERE id = ?1 AND state IN ('queued', 'running') AND worker IS NOT ?2");
    st->bind_all(id, worker, unix_now_ms()).run();
    return connection_.changes() > 0;
}

bool Store::requeue_job(std::int64_t id) {
    auto st = connection_.cached(std::string(requeue_set_sql) + "AND id = ?2");
    st->bind_all(unix_now_ms(), id).run();
    return connection_.changes() > 0;
}

bool Store::set_stage(std::int64_t id, const std::string& stage) {
    auto st = connection_.cached("UPDATE jobs SET stage = ?2, updated_ms = ?3 "
                                 "WHERE id = ?1 AND state IN ('queued', 'running') "
                                 "AND stage IS NOT ?2");
    st->bind_all(id, stage, unix_now_ms()).run();
    return connection_.changes() > 0;
}

bool Store::save_checkpoint(std::int64_t id, std::span<const std::uint8_t> data) {
    // INSERT ... SELECT writes nothing for an unknown job, nor for one that is not running (a
    // late write after the job ended); "WHERE" keeps ON CONFLICT unambiguous.
    auto st = connection_.cached(
        "INSERT INTO checkpoints (job_id, data, updated_ms) SELECT id, ?2, ?3 FROM jobs "
        "WHERE id = ?1 AND state = 'running' ON CONFLICT (job_id) DO UPDATE SET data = "
        "excluded.data, "
        "updated_ms = excluded.updated_ms");
    st->bind(1, id).bind(2, data).bind(3, unix_now_ms()).run();
    return connection_.changes() > 0;
}

std::optional<Blob> Store::load_checkpoint(std::int64_t id) {
    auto st = connection_.cached("SELECT data FROM checkpoints WHERE job_id = ?1");
    st->bind(1, id);
    if (!st->step()) return std::nullopt;
    return st->column_blob(0);
}

} // namespace vsl::db
