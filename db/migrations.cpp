#include "db/migrations.hpp"

#include "db/connection.hpp"
#include "db/error.hpp"
#include "db/transaction.hpp"

#include <sqlite3.h>

#include <string>

namespace vsl::db {

namespace {

// Timestamps are Unix epoch milliseconds (UTC). JSON columns hold canonical JSON text.
constexpr std::string_view jobs_schema = R"sql(
CREATE TABLE campaigns (
    id          INTEGER PRIMARY KEY,
    kind        TEXT    NOT NULL,
    spec        TEXT    NOT NULL CHECK (json_valid(spec)),
    state       TEXT    NOT NULL DEFAULT 'open',
    created_ms  INTEGER NOT NULL,
    updated_ms  INTEGER NOT NULL,
    summary     TEXT    CHECK (summary IS NULL OR json_valid(summary))
);

CREATE TABLE jobs (
    id               INTEGER PRIMARY KEY,
    kind             TEXT    NOT NULL,
    spec             TEXT    NOT NULL CHECK (json_valid(spec)),
    state            TEXT    NOT NULL DEFAULT 'queued'
                     CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    progress         REAL    NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),
    eta_s            REAL,
    stage            TEXT    NOT NULL DEFAULT '',
    priority         INTEGER NOT NULL DEFAULT 0,
    attempts         INTEGER NOT NULL DEFAULT 0,
    worker           TEXT,
    campaign_id      INTEGER REFERENCES campaigns (id) ON DELETE SET NULL,
    created_ms       INTEGER NOT NULL,
    started_ms       INTEGER,
    finished_ms      INTEGER,
    updated_ms       INTEGER NOT NULL,
    error            TEXT,
    cancel_requested INTEGER NOT NULL DEFAULT 0 CHECK (cancel_requested IN (0, 1))
);
CREATE INDEX jobs_queue ON jobs (state, priority DESC, created_ms, id);
CREATE INDEX jobs_campaign ON jobs (campaign_id, id);
CREATE INDEX jobs_running_worker ON jobs (worker) WHERE state = 'running';

-- Kept apart from jobs so that progress updates do not rewrite a large blob.
CREATE TABLE checkpoints (
    job_id     INTEGER PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    data       BLOB    NOT NULL,
    updated_ms INTEGER NOT NULL
);

-- The result summary of a job (one per job).
CREATE TABLE summaries (
    job_id     INTEGER PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    summary    TEXT    NOT NULL CHECK (json_valid(summary)),
    updated_ms INTEGER NOT NULL
);

CREATE TABLE samples (
    id         INTEGER PRIMARY KEY,
    job_id     INTEGER REFERENCES jobs (id) ON DELETE SET NULL,
    name       TEXT    NOT NULL,
    created_ms INTEGER NOT NULL,
    metadata   TEXT    NOT NULL DEFAULT '{}' CHECK (json_valid(metadata)),
    packing    BLOB
);
CREATE INDEX samples_job ON samples (job_id);
)sql";

constexpr std::string_view data_schema = R"sql(
-- A named table of float64 columns produced by a job. Each column is stored in chunks of
-- chunk_rows values (the last chunk may be shorter), each a little-endian float64 BLOB.
CREATE TABLE series (
    id         INTEGER PRIMARY KEY,
    job_id     INTEGER NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    name       TEXT    NOT NULL,
    columns    TEXT    NOT NULL CHECK (json_valid(columns)),
    row_count  INTEGER NOT NULL DEFAULT 0 CHECK (row_count >= 0),
    chunk_rows INTEGER NOT NULL CHECK (chunk_rows > 0),
    UNIQUE (job_id, name)
);

CREATE TABLE series_chunks (
    series_id INTEGER NOT NULL REFERENCES series (id) ON DELETE CASCADE,
    col       INTEGER NOT NULL,
    chunk     INTEGER NOT NULL,
    data      BLOB    NOT NULL,
    PRIMARY KEY (series_id, col, chunk)
);

-- Laboratory reference data (measured curves) to compare with; one BLOB per column.
CREATE TABLE reference_sets (
    id         INTEGER PRIMARY KEY,
    name       TEXT    NOT NULL UNIQUE,
    columns    TEXT    NOT NULL CHECK (json_valid(columns)),
    units      TEXT    NOT NULL DEFAULT '{}' CHECK (json_valid(units)),
    row_count  INTEGER NOT NULL CHECK (row_count >= 0),
    created_ms INTEGER NOT NULL
);

CREATE TABLE reference_columns (
    reference_id INTEGER NOT NULL REFERENCES reference_sets (id) ON DELETE CASCADE,
    col          INTEGER NOT NULL,
    data         BLOB    NOT NULL,
    PRIMARY KEY (reference_id, col)
);
)sql";

// A job may wait for another (a campaign's tests wait for the generation of their sample).
constexpr std::string_view dependency_schema = R"sql(
ALTER TABLE jobs ADD COLUMN depends_on INTEGER REFERENCES jobs (id) ON DELETE SET NULL;
CREATE INDEX jobs_depends_on ON jobs (depends_on) WHERE depends_on IS NOT NULL;
)sql";

// Which executor runs a job: 'local' (the service's worker processes claim it) or 'slurm' (the
// Slurm executor submits it as a task of a job array). external_id is the job's name in its
// executor while it has one there (Slurm: "<array job id>_<task id>"), so that the service can
// follow it, and cancel it, across its own restarts.
constexpr std::string_view executor_schema = R"sql(
ALTER TABLE jobs ADD COLUMN executor TEXT NOT NULL DEFAULT 'local'
    CHECK (executor IN ('local', 'slurm'));
ALTER TABLE jobs ADD COLUMN external_id TEXT;
DROP INDEX jobs_queue;
CREATE INDEX jobs_queue ON jobs (executor, state, priority DESC, created_ms, id);
CREATE INDEX jobs_external ON jobs (external_id) WHERE external_id IS NOT NULL;
)sql";

// A checkpoint is of use while its job can still run: once the job is done or cancelled it goes,
// in the same transaction as the state change (a 10 000-sphere checkpoint is a few MB, and a
// campaign leaves hundreds of finished jobs). A failed job keeps its last one, for inspection.
constexpr std::string_view checkpoint_lifetime_schema = R"sql(
DELETE FROM checkpoints WHERE job_id IN
    (SELECT id FROM jobs WHERE state IN ('done', 'cancelled'));
CREATE TRIGGER jobs_ended_drop_checkpoint AFTER UPDATE OF state ON jobs
    WHEN NEW.state IN ('done', 'cancelled')
BEGIN
    DELETE FROM checkpoints WHERE job_id = NEW.id;
END;
)sql";

// The first answer to a request that carried an Idempotency-Key, so that a client retrying after
// a lost answer gets that answer again instead of a second job. `request` fingerprints the body
// and query: a key reused for another request is refused, not answered with the first.
constexpr std::string_view idempotency_schema = R"sql(
CREATE TABLE idempotency_keys (
    route      TEXT NOT NULL,
    key        TEXT NOT NULL,
    request    TEXT NOT NULL,
    status     INTEGER NOT NULL,
    response   TEXT NOT NULL,
    location   TEXT,
    created_ms INTEGER NOT NULL,
    PRIMARY KEY (route, key)
) WITHOUT ROWID;
)sql";

// States of a test's sample along its loading (its spheres, spins and contact forces, in the
// jobs layer's compact encoding), by the row of its main series each was taken at: a resumed
// job that takes one again replaces it, never doubles it. They outlive the job's checkpoint:
// they are its record, what the 3D view and the VTK series show of a finished test.
constexpr std::string_view snapshots_schema = R"sql(
CREATE TABLE snapshots (
    job_id       INTEGER NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    record       INTEGER NOT NULL CHECK (record >= 0),
    axial_strain REAL    NOT NULL,
    time_s       REAL    NOT NULL,
    is_end       INTEGER NOT NULL DEFAULT 0 CHECK (is_end IN (0, 1)),
    data         BLOB    NOT NULL,
    created_ms   INTEGER NOT NULL,
    PRIMARY KEY (job_id, record)
);
)sql";

constexpr Migration all_migrations[] = {
    {1, "jobs, campaigns, checkpoints, summaries, samples", jobs_schema},
    {2, "series and reference data", data_schema},
    {3, "job dependencies", dependency_schema},
    {4, "executor and external id of jobs", executor_schema},
    {5, "checkpoints end with their jobs", checkpoint_lifetime_schema},
    {6, "answers of idempotent requests", idempotency_schema},
    {7, "snapshots of tests' samples", snapshots_schema},
};

} // namespace

std::span<const Migration> migrations() {
    return all_migrations;
}

int schema_version(Connection& connection) {
    Statement st = connection.prepare("PRAGMA user_version");
    return st.step() ? static_cast<int>(st.column_int64(0)) : 0;
}

int migrate(Connection& connection, std::span<const Migration> steps) {
    for (std::size_t i = 0; i < steps.size(); ++i) {
        if (steps[i].version != static_cast<int>(i) + 1) {
            throw Error(SQLITE_MISUSE, "migration versions must be 1, 2, 3 ...");
        }
    }
    const int latest = static_cast<int>(steps.size());
    if (schema_version(connection) == latest) return latest; // common case: no write lock
    Transaction tx(connection);
    const int current = schema_version(connection);
    if (current > latest) {
        throw Error(SQLITE_MISUSE, "database '" + connection.path() + "' has schema version " +
                                       std::to_string(current) + ", newer than this program's " +
                                       std::to_string(latest));
    }
    for (const Migration& step : steps.subspan(static_cast<std::size_t>(current))) {
        connection.exec(step.script);
        // PRAGMA takes no parameters; the version is a program constant, not a value.
        connection.exec("PRAGMA user_version = " + std::to_string(step.version));
    }
    tx.commit();
    return latest > current ? latest : current;
}

} // namespace vsl::db
