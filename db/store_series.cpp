// Store: series, column-major float64 tables stored per column in chunks of
// series_chunk_rows little-endian values.
#include "db/store.hpp"

#include "db/error.hpp"
#include "db/json_text.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <stdexcept>

namespace vsl::db {

namespace {

struct SeriesHead {
    std::int64_t id = 0;
    std::vector<std::string> columns;
    std::int64_t rows = 0;
    std::int64_t chunk_rows = 0;
};

std::optional<SeriesHead> find_series(Connection& connection, std::int64_t job_id,
                                      const std::string& name) {
    auto st = connection.cached("SELECT id, columns, row_count, chunk_rows FROM series "
                                "WHERE job_id = ?1 AND name = ?2");
    st->bind_all(job_id, name);
    if (!st->step()) return std::nullopt;
    return SeriesHead{st->column<std::int64_t>(0), from_json_array(st->column_text(1)),
                      st->column<std::int64_t>(2), st->column<std::int64_t>(3)};
}

[[noreturn]] void corrupt(const std::string& what) {
    throw Error(SQLITE_CORRUPT, "series data inconsistent: " + what);
}

} // namespace

std::int64_t Store::create_series(std::int64_t job_id, const std::string& name,
                                  const std::vector<std::string>& columns) {
    auto st =
        connection_.cached("INSERT INTO series (job_id, name, columns, row_count, chunk_rows) "
                           "VALUES (?1, ?2, ?3, 0, ?4) RETURNING id");
    st->bind_all(job_id, name, to_json_array(columns), series_chunk_rows);
    st->step();
    const auto id = st->column<std::int64_t>(0);
    st->run();
    return id;
}

void Store::append_rows(std::int64_t series_id, std::int64_t chunk_rows, std::int64_t old_rows,
                        const Columns& data) {
    const auto n = static_cast<std::int64_t>(data.front().size());
    if (n == 0) return;
    auto upsert = connection_.cached(
        "INSERT INTO series_chunks (series_id, col, chunk, data) VALUES (?1, ?2, ?3, ?4) "
        "ON CONFLICT (series_id, col, chunk) DO UPDATE SET data = excluded.data");
    Blob buffer;
    for (std::size_t c = 0; c < data.size(); ++c) {
        const std::span<const double> values(data[c]);
        std::int64_t chunk = old_rows / chunk_rows;
        std::int64_t filled = old_rows % chunk_rows;
        buffer.clear();
        if (filled > 0) { // the last chunk is partial: extend it
            auto load = connection_.cached(
                "SELECT data FROM series_chunks WHERE series_id = ?1 AND col = ?2 AND chunk = ?3");
            load->bind_all(series_id, static_cast<std::int64_t>(c), chunk);
            if (!load->step()) corrupt("missing last chunk");
            const auto bytes = load->column_bytes(0);
            if (static_cast<std::int64_t>(f64_count(bytes)) != filled) corrupt("short chunk");
            buffer.assign(bytes.begin(), bytes.end());
        }
        for (std::int64_t pos = 0; pos < n;) {
            const std::int64_t take = std::min(chunk_rows - filled, n - pos);
            encode_f64(
                values.subspan(static_cast<std::size_t>(pos), static_cast<std::size_t>(take)),
                buffer);
            upsert->bind_all(series_id, static_cast<std::int64_t>(c), chunk, buffer).run();
            buffer.clear();
            filled = 0;
            ++chunk;
            pos += take;
        }
    }
    auto count = connection_.cached("UPDATE series SET row_count = row_count + ?2 WHERE id = ?1");
    count->bind_all(series_id, n).run();
}

void Store::write_series(std::int64_t job_id, const std::string& name,
                         const std::vector<std::string>& columns, const Columns& data) {
    check_columns(columns, data);
    Transaction tx(connection_);
    if (auto old = find_series(connection_, job_id, name)) {
        auto chunks = connection_.cached("DELETE FROM series_chunks WHERE series_id = ?1");
        chunks->bind(1, old->id).run();
        auto head = connection_.cached("DELETE FROM series WHERE id = ?1");
        head->bind(1, old->id).run();
    }
    const std::int64_t id = create_series(job_id, name, columns);
    append_rows(id, series_chunk_rows, 0, data);
    tx.commit();
}

void Store::append_series(std::int64_t job_id, const std::string& name,
                          const std::vector<std::string>& columns, const Columns& data) {
    check_columns(columns, data);
    Transaction tx(connection_);
    auto head = find_series(connection_, job_id, name);
    if (!head) {
        head = SeriesHead{create_series(job_id, name, columns), columns, 0, series_chunk_rows};
    } else if (head->columns != columns) {
        throw std::invalid_argument("append_series: columns differ from those of series '" + name +
                                    "'");
    }
    append_rows(head->id, head->chunk_rows, head->rows, data);
    tx.commit();
}

std::optional<SeriesData> Store::read_series(std::int64_t job_id, const std::string& name,
                                             const std::vector<std::string>& columns,
                                             std::size_t begin, std::size_t end,
                                             std::size_t stride) {
    if (stride == 0) throw std::invalid_argument("read_series: stride must be positive");
    const ReadTransaction snapshot(connection_); // all columns from one state of the file
    const auto head = find_series(connection_, job_id, name);
    if (!head) return std::nullopt;

    SeriesData out;
    out.columns = columns.empty() ? head->columns : columns;
    std::vector<std::int64_t> indices;
    for (const auto& column : out.columns) {
        const auto it = std::find(head->columns.begin(), head->columns.end(), column);
        if (it == head->columns.end()) {
            throw std::invalid_argument("series '" + name + "' has no column '" + column + "'");
        }
        indices.push_back(it - head->columns.begin());
    }
    out.data.resize(out.columns.size());
    end = std::min(end, static_cast<std::size_t>(head->rows));
    if (begin >= end) return out;

    const auto cr = static_cast<std::size_t>(head->chunk_rows);
    const std::size_t expected = (end - begin + stride - 1) / stride;
    auto st = connection_.cached("SELECT chunk, data FROM series_chunks WHERE series_id = ?1 AND "
                                 "col = ?2 AND chunk BETWEEN ?3 AND ?4 ORDER BY chunk");
    for (std::size_t k = 0; k < indices.size(); ++k) {
        std::vector<double>& values = out.data[k];
        values.reserve(expected);
        st->reset();
        st->bind_all(head->id, indices[k], static_cast<std::int64_t>(begin / cr),
                     static_cast<std::int64_t>((end - 1) / cr));
        std::size_t next = begin; // next row to take
        while (st->step() && next < end) {
            const auto base = static_cast<std::size_t>(st->column<std::int64_t>(0)) * cr;
            const auto bytes = st->column_bytes(1);
            const std::size_t count = std::min(f64_count(bytes), end - base);
            if (base > next) corrupt("missing chunk");
            if (next - base >= count) continue;
            const std::size_t before = values.size();
            decode_f64(bytes.first(8 * count), next - base, stride, values);
            next += (values.size() - before) * stride;
        }
        if (values.size() != expected) corrupt("fewer values than row_count");
    }
    return out;
}

std::vector<SeriesInfo> Store::series_info(std::int64_t job_id) {
    auto st = connection_.cached(
        "SELECT name, columns, row_count FROM series WHERE job_id = ?1 ORDER BY name");
    st->bind(1, job_id);
    std::vector<SeriesInfo> out;
    while (st->step()) {
        out.push_back(
            {st->column_text(0), from_json_array(st->column_text(1)), st->column<std::int64_t>(2)});
    }
    return out;
}

} // namespace vsl::db
