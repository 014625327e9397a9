// Store: the snapshots of tests' samples.
#include "db/store.hpp"

#include "db/clock.hpp"

namespace vsl::db {

namespace {

SnapshotInfo read_snapshot_info(const Statement& st) {
    return {st.column<std::int64_t>(0), st.column<double>(1),
            st.column<double>(2),       st.column<std::int64_t>(3) != 0,
            st.column<std::int64_t>(4), st.column<std::int64_t>(5)};
}

constexpr const char* snapshot_columns_sql =
    "SELECT record, axial_strain, time_s, is_end, length(data), created_ms";

} // namespace

bool Store::put_snapshot(std::int64_t job_id, const NewSnapshot& s) {
    // as save_checkpoint: INSERT ... SELECT writes nothing for a job that is not running
    auto st = connection_.cached(
        "INSERT INTO snapshots (job_id, record, axial_strain, time_s, is_end, data, created_ms) "
        "SELECT id, ?2, ?3, ?4, ?5, ?6, ?7 FROM jobs WHERE id = ?1 AND state = 'running' "
        "ON CONFLICT (job_id, record) DO UPDATE SET axial_strain = excluded.axial_strain, "
        "time_s = excluded.time_s, is_end = excluded.is_end, data = excluded.data, "
        "created_ms = excluded.created_ms");
    st->bind_all(job_id, s.record, s.axial_strain, s.time_s, s.end, s.data, unix_now_ms());
    st->run();
    return connection_.changes() > 0;
}

std::vector<SnapshotInfo> Store::list_snapshots(std::int64_t job_id) {
    auto st = connection_.cached(std::string(snapshot_columns_sql) +
                                 " FROM snapshots WHERE job_id = ?1 ORDER BY record");
    st->bind(1, job_id);
    std::vector<SnapshotInfo> out;
    while (st->step()) out.push_back(read_snapshot_info(*st));
    return out;
}

std::optional<SnapshotRow> Store::get_snapshot(std::int64_t job_id, std::int64_t record) {
    auto st = connection_.cached(std::string(snapshot_columns_sql) +
                                 ", data FROM snapshots WHERE job_id = ?1 AND record = ?2");
    st->bind(1, job_id).bind(2, record);
    if (!st->step()) return std::nullopt;
    return SnapshotRow{read_snapshot_info(*st), st->column_blob(6)};
}

} // namespace vsl::db
