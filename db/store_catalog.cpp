// Store: samples, campaigns and reference data.
#include "db/store.hpp"

#include "db/clock.hpp"
#include "db/json_text.hpp"

#include <algorithm>

namespace vsl::db {

namespace {

CampaignRow read_campaign(const Statement& st) {
    return {st.column<std::int64_t>(0),
            st.column<std::string>(1),
            st.column<std::string>(2),
            st.column<std::string>(3),
            st.column<std::int64_t>(4),
            st.column<std::int64_t>(5),
            st.column<std::optional<std::string>>(6)};
}

constexpr const char* select_campaign_sql =
    "SELECT id, kind, spec, state, created_ms, updated_ms, summary FROM campaigns ";

ReferenceInfo read_reference_info(const Statement& st) {
    return {st.column<std::int64_t>(0),         st.column<std::string>(1),
            from_json_array(st.column_text(2)), st.column<std::string>(3),
            st.column<std::int64_t>(4),         st.column<std::int64_t>(5)};
}

constexpr const char* select_reference_sql =
    "SELECT id, name, columns, units, row_count, created_ms FROM reference_sets ";

} // namespace

// ---- samples ------------------------------------------------------------------------------

std::int64_t Store::insert_sample(const NewSample& sample) {
    auto st =
        connection_.cached("INSERT INTO samples (job_id, name, created_ms, metadata, packing) "
                           "VALUES (?1, ?2, ?3, ?4, ?5) RETURNING id");
    st->bind_all(sample.job_id, sample.name, unix_now_ms(), canonical_json(sample.metadata_json),
                 sample.packing);
    st->step();
    const auto id = st->column<std::int64_t>(0);
    st->run();
    return id;
}

std::optional<SampleRow> Store::get_sample(std::int64_t id) {
    auto st = connection_.cached(
        "SELECT id, job_id, name, created_ms, metadata, packing FROM samples WHERE id = ?1");
    st->bind(1, id);
    if (!st->step()) return std::nullopt;
    return SampleRow{st->column<std::int64_t>(0), st->column<std::optional<std::int64_t>>(1),
                     st->column<std::string>(2),  st->column<std::int64_t>(3),
                     st->column<std::string>(4),  st->column_blob(5)};
}

std::vector<std::int64_t> Store::samples_of_job(std::int64_t job_id) {
    auto st = connection_.cached("SELECT id FROM samples WHERE job_id = ?1 ORDER BY id");
    st->bind(1, job_id);
    std::vector<std::int64_t> ids;
    while (st->step()) ids.push_back(st->column<std::int64_t>(0));
    return ids;
}

// ---- campaigns ----------------------------------------------------------------------------

std::int64_t Store::insert_campaign(const NewCampaign& campaign) {
    auto st =
        connection_.cached("INSERT INTO campaigns (kind, spec, state, created_ms, updated_ms) "
                           "VALUES (?1, ?2, ?3, ?4, ?4) RETURNING id");
    st->bind_all(campaign.kind, canonical_json(campaign.spec_json), campaign.state, unix_now_ms());
    st->step();
    const auto id = st->column<std::int64_t>(0);
    st->run();
    return id;
}

std::optional<CampaignRow> Store::get_campaign(std::int64_t id) {
    auto st = connection_.cached(std::string(select_campaign_sql) + "WHERE id = ?1");
    st->bind(1, id);
    if (!st->step()) return std::nullopt;
    return read_campaign(*st);
}

std::vector<CampaignRow> Store::list_campaigns(std::int64_t offset, std::int64_t limit) {
    auto st =
        connection_.cached(std::string(select_campaign_sql) + "ORDER BY id LIMIT ?1 OFFSET ?2");
    st->bind_all(limit < 0 ? std::int64_t{-1} : limit, std::max<std::int64_t>(offset, 0));
    std::vector<CampaignRow> rows;
    while (st->step()) rows.push_back(read_campaign(*st));
    return rows;
}

bool Store::set_campaign_state(std::int64_t id, const std::string& state) {
    auto st = connection_.cached("UPDATE campaigns SET state = ?2, updated_ms = ?3 WHERE id = ?1");
    st->bind_all(id, state, unix_now_ms()).run();
    return connection_.changes() > 0;
}

bool Store::set_campaign_summary(std::int64_t id, const std::string& summary_json) {
    auto st =
        connection_.cached("UPDATE campaigns SET summary = ?2, updated_ms = ?3 WHERE id = ?1");
    st->bind_all(id, canonical_json(summary_json), unix_now_ms()).run();
    return connection_.changes() > 0;
}

bool Store::delete_campaign(std::int64_t id) {
    auto st = connection_.cached("DELETE FROM campaigns WHERE id = ?1");
    st->bind(1, id).run();
    return connection_.changes() > 0;
}

// ---- reference data -----------------------------------------------------------------------

std::int64_t Store::insert_reference(const NewReference& reference) {
    const std::size_t rows = check_columns(reference.columns, reference.data);
    Transaction tx(connection_);
    std::int64_t id = 0;
    {
        auto st = connection_.cached(
            "INSERT INTO reference_sets (name, columns, units, row_count, created_ms) "
            "VALUES (?1, ?2, ?3, ?4, ?5) RETURNING id");
        st->bind_all(reference.name, to_json_array(reference.columns),
                     canonical_json(reference.units_json), static_cast<std::int64_t>(rows),
                     unix_now_ms());
        st->step();
        id = st->column<std::int64_t>(0);
        st->run();
    }
    auto st = connection_.cached(
        "INSERT INTO reference_columns (reference_id, col, data) VALUES (?1, ?2, ?3)");
    Blob bytes;
    for (std::size_t c = 0; c < reference.data.size(); ++c) {
        bytes.clear();
        encode_f64(reference.data[c], bytes);
        st->bind_all(id, static_cast<std::int64_t>(c), bytes).run();
    }
    tx.commit();
    return id;
}

std::optional<ReferenceRow> Store::read_reference(std::optional<ReferenceInfo> info) {
    if (!info) return std::nullopt;
    const std::size_t n_columns = info->columns.size();
    ReferenceRow row{std::move(*info), Columns(n_columns)};
    auto st = connection_.cached(
        "SELECT col, data FROM reference_columns WHERE reference_id = ?1 ORDER BY col");
    st->bind(1, row.info.id);
    while (st->step()) {
        const auto c = static_cast<std::size_t>(st->column<std::int64_t>(0));
        if (c < row.data.size()) decode_f64(st->column_bytes(1), 0, 1, row.data[c]);
    }
    return row;
}

std::optional<ReferenceRow> Store::get_reference(std::int64_t id) {
    const ReadTransaction snapshot(connection_);
    std::optional<ReferenceInfo> info;
    {
        auto st = connection_.cached(std::string(select_reference_sql) + "WHERE id = ?1");
        st->bind(1, id);
        if (st->step()) info = read_reference_info(*st);
    }
    return read_reference(std::move(info));
}

std::optional<ReferenceRow> Store::find_reference(const std::string& name) {
    const ReadTransaction snapshot(connection_);
    std::optional<ReferenceInfo> info;
    {
        auto st = connection_.cached(std::string(select_reference_sql) + "WHERE name = ?1");
        st->bind(1, name);
        if (st->step()) info = read_reference_info(*st);
    }
    return read_reference(std::move(info));
}

std::vector<ReferenceInfo> Store::list_references() {
    auto st = connection_.cached(std::string(select_reference_sql) + "ORDER BY name");
    std::vector<ReferenceInfo> out;
    while (st->step()) out.push_back(read_reference_info(*st));
    return out;
}

bool Store::delete_reference(std::int64_t id) {
    Transaction tx(connection_);
    auto columns = connection_.cached("DELETE FROM reference_columns WHERE reference_id = ?1");
    columns->bind(1, id).run();
    auto head = connection_.cached("DELETE FROM reference_sets WHERE id = ?1");
    head->bind(1, id).run();
    const bool deleted = connection_.changes() > 0;
    tx.commit();
    return deleted;
}

} // namespace vsl::db

namespace vsl::db {

// ---- idempotent requests ------------------------------------------------------------------

std::optional<StoredAnswer> Store::find_answer(const std::string& route, const std::string& key) {
    auto st = connection_.cached("SELECT request, status, response, location FROM "
                                 "idempotency_keys WHERE route = ?1 AND key = ?2");
    st->bind_all(route, key);
    if (!st->step()) return std::nullopt;
    return StoredAnswer{st->column<std::string>(0), static_cast<int>(st->column<std::int64_t>(1)),
                        st->column<std::string>(2), st->column<std::optional<std::string>>(3)};
}

void Store::put_answer(const std::string& route, const std::string& key,
                       const StoredAnswer& answer) {
    auto st = connection_.cached(
        "INSERT INTO idempotency_keys (route, key, request, status, response, location, "
        "created_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    st->bind_all(route, key, answer.request, static_cast<std::int64_t>(answer.status),
                 answer.response, answer.location, unix_now_ms())
        .run();
}

} // namespace vsl::db
