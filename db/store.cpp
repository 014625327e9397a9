#include "db/store.hpp"

#include "db/clock.hpp"
#include "db/json_text.hpp"
#include "db/migrations.hpp"

namespace vsl::db {

Store::Store(const std::string& path, const ConnectionOptions& options)
    : Store(Connection(path, options)) {}

Store::Store(Connection connection) : connection_(std::move(connection)) {
    migrate(connection_);
}

int Store::schema_version() {
    return vsl::db::schema_version(connection_);
}

std::string Store::integrity_check() {
    auto st = connection_.cached("PRAGMA integrity_check");
    std::string report;
    while (st->step()) {
        if (!report.empty()) report += '\n';
        report += st->column_text(0);
    }
    return report;
}

void Store::put_summary(std::int64_t job_id, const std::string& summary_json) {
    auto st = connection_.cached(
        "INSERT INTO summaries (job_id, summary, updated_ms) VALUES (?1, ?2, ?3) "
        "ON CONFLICT (job_id) DO UPDATE SET summary = excluded.summary, "
        "updated_ms = excluded.updated_ms");
    st->bind_all(job_id, canonical_json(summary_json), unix_now_ms()).run();
}

std::optional<std::string> Store::get_summary(std::int64_t job_id) {
    auto st = connection_.cached("SELECT summary FROM summaries WHERE job_id = ?1");
    st->bind(1, job_id);
    if (!st->step()) return std::nullopt;
    return st->column_text(0);
}

} // namespace vsl::db
