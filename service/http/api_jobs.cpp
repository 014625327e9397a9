// The job routes: submit, list, one job, cancel, its series; and the samples jobs make.
#include "service/http/api_handlers.hpp"

#include "analysis/reference_csv.hpp"
#include "engine/packing_io.hpp"
#include "jobs/snapshot.hpp"
#include "service/queue/submit.hpp"

#include <algorithm>

namespace vsl::service {

using namespace vsl::analysis; // comparisons and reference CSV
using namespace api_detail;
using nlohmann::json;

Response Api::Handlers::submit_job(const Request& r) const {
    check_body_size(r, options.max_spec_bytes);
    const std::int64_t priority = int_param(r, "priority", 0, -1'000'000, 1'000'000);
    const bool dry_run = bool_param(r, "dry_run");
    const std::string executor = r.query_value("executor").value_or(options.default_executor);
    check_executor(executor);
    const json spec = body_json(r);
    std::vector<Problem> problems;
    Submission s = parse_submission(spec, problems); // beside the other requests, no lock
    s.executor = executor;
    if (dry_run || !problems.empty()) {
        check_stored(*stores.acquire(), spec, s, problems);
        if (!problems.empty()) throw invalid_spec("job", problems);
        return json_response(200, {{"valid", true},
                                   {"kind", jobs::to_string(s.spec.kind)},
                                   {"executor", s.executor},
                                   {"spec", s.canonical}});
    }
    const auto insert = [&](db::Store& writer) {
        check_stored(writer, spec, s, problems); // in the insert's transaction: still true at it
        if (!problems.empty()) throw invalid_spec("job", problems);
        return queue_job(writer, s, priority);
    };
    const auto created = [&](std::int64_t id) {
        Response res = json_response(201, {{"id", id},
                                           {"state", "queued"},
                                           {"kind", jobs::to_string(s.spec.kind)},
                                           {"executor", s.executor},
                                           {"spec", s.canonical}});
        res.headers["Location"] = "/api/jobs/" + std::to_string(id);
        return res;
    };
    // Answered after the commit of the batch that holds the insert (db/group_commit.hpp). The
    // answer is made outside the batch, unless an Idempotency-Key stores it beside the job.
    std::int64_t id = 0;
    std::optional<Response> keyed;
    writes.run([&](db::Store& writer) {
        if (r.header("Idempotency-Key"))
            keyed =
                idempotent(writer, r, "POST /api/jobs", [&] { return created(insert(writer)); });
        else
            id = insert(writer);
    });
    return keyed ? std::move(*keyed) : created(id);
}

Response Api::Handlers::list_jobs(const Request& r) const {
    db::JobFilter f;
    if (auto states = r.query_value("state")) {
        for (const std::string& name : split_list(*states)) {
            try {
                f.states.push_back(db::job_state_from_string(name));
            } catch (const std::invalid_argument&) {
                throw ApiError::bad_field("state", "'" + name +
                                                       "' is not one of queued, running, "
                                                       "done, failed, cancelled");
            }
        }
    }
    if (auto kind = r.query_value("kind")) {
        const auto kinds = jobs::job_kinds();
        if (std::find(kinds.begin(), kinds.end(), *kind) == kinds.end())
            throw ApiError::bad_field("kind", "'" + *kind + "' is not a job kind");
        f.kind = *kind;
    }
    if (auto c = r.query_value("campaign")) f.campaign_id = parse_int("campaign", *c);
    f.offset = int_param(r, "offset", 0, 0, INT64_MAX);
    f.limit = int_param(r, "limit", 100, 1, 1000);
    if (auto order = r.query_value("order")) {
        if (*order != "asc" && *order != "desc")
            throw ApiError::bad_field("order", "'" + *order + "' is not one of asc, desc");
        f.newest_first = *order == "desc";
    }
    auto store = stores.acquire();
    std::vector<db::JobRow> rows;
    std::int64_t total = 0;
    {
        db::ReadTransaction snapshot(store->connection()); // page and total agree
        rows = store->list_jobs(f);
        total = store->count_jobs(f);
    }
    json list = json::array();
    for (const auto& j : rows) list.push_back(job_json(j));
    return json_response(
        200, {{"jobs", list}, {"total", total}, {"offset", f.offset}, {"limit", f.limit}});
}

Response Api::Handlers::get_job(const Request& r) const {
    const std::int64_t id = path_id(r);
    auto store = stores.acquire();
    db::ReadTransaction snapshot(store->connection());
    const db::JobRow job = require_job(*store, id);
    json j = job_json(job);
    j["spec"] = parse_json_text(job.spec_json);
    auto summary = store->get_summary(id);
    j["summary"] = summary ? parse_json_text(*summary) : json(nullptr);
    json series = json::array();
    // a job that has not finished shows its series so far; its result replaces them
    const bool partial = job.state != db::JobState::done;
    for (const auto& s : store->series_info(id))
        series.push_back(
            {{"name", s.name}, {"columns", s.columns}, {"rows", s.rows}, {"partial", partial}});
    j["series"] = series;
    j["samples"] = store->samples_of_job(id);
    return json_response(200, j);
}

Response Api::Handlers::cancel_job(const Request& r) const {
    const std::int64_t id = path_id(r);
    auto store = stores.acquire();
    auto state = store->request_cancel(id);
    if (!state) {
        const db::JobRow job = require_job(*store, id);
        throw ApiError::conflict("job " + std::to_string(id) + " is already " +
                                 std::string(db::to_string(job.state)));
    }
    const bool now = *state == db::JobState::cancelled;
    return json_response(
        now ? 200 : 202,
        {{"id", id}, {"state", std::string(db::to_string(*state))}, {"cancel_requested", true}});
}

Response Api::Handlers::job_series(const Request& r) const {
    const std::int64_t id = path_id(r);
    const std::string name = r.query_value("name").value_or("main");
    std::vector<std::string> columns, fields;
    if (auto cols = r.query_value("columns")) {
        for (auto& c : split_list(*cols)) {
            columns.push_back(c);
            fields.push_back("columns");
        }
    }
    for (const char* axis : {"x", "y"}) {
        if (auto c = r.query_value(axis)) {
            columns.push_back(*c);
            fields.push_back(axis);
        }
    }
    const auto begin = static_cast<std::size_t>(int_param(r, "begin", 0, 0, INT64_MAX));
    const auto end = static_cast<std::size_t>(int_param(r, "end", INT64_MAX, 0, INT64_MAX));
    const auto stride = static_cast<std::size_t>(int_param(r, "stride", 1, 1, INT64_MAX));
    const bool csv = wants_csv(r);

    auto store = stores.acquire();
    db::ReadTransaction snapshot(store->connection());
    const db::JobRow job = require_job(*store, id);
    std::optional<db::SeriesInfo> info;
    for (auto& s : store->series_info(id))
        if (s.name == name) info = s;
    if (!info)
        throw ApiError::not_found("job " + std::to_string(id) + " has no series '" + name +
                                  "' (state " + std::string(db::to_string(job.state)) + ")");
    check_columns(info->columns, columns, fields, "series '" + name + "'");
    const std::size_t limit = std::min<std::size_t>(end, info->rows);
    const std::size_t rows_out = limit > begin ? (limit - begin + stride - 1) / stride : 0;
    if (rows_out * (columns.empty() ? info->columns.size() : columns.size()) >
        options.max_series_values)
        throw ApiError::bad_field("stride", "the answer would be too large; raise stride or "
                                            "narrow begin/end");
    auto data = store->read_series(id, name, columns, begin, end, stride);
    if (csv) return text_response(200, "text/csv", format_csv(data->columns, data->data));
    return json_response(200, {{"job_id", id},
                               {"name", name},
                               {"partial", job.state != db::JobState::done},
                               {"columns", data->columns},
                               {"rows", data->data.empty() ? 0 : data->data[0].size()},
                               {"data", data->data}});
}

Response Api::Handlers::get_sample(const Request& r) const {
    const std::int64_t id = path_id(r);
    const std::string format = r.query_value("format").value_or("json");
    if (format != "json" && format != "packing")
        throw ApiError::bad_field("format", "'" + format + "' is not one of json, packing");
    auto store = stores.acquire();
    auto sample = store->get_sample(id);
    if (!sample) throw ApiError::not_found("no sample with id " + std::to_string(id));
    if (format == "packing") {
        std::optional<jobs::SampleSnapshot> snap;
        try {
            snap = jobs::snapshot_from_checkpoint(
                std::string(sample->packing.begin(), sample->packing.end()));
        } catch (const std::exception& e) {
            throw ApiError(422, "unreadable_sample",
                           "sample " + std::to_string(id) +
                               " holds no packing this build can read: " + e.what());
        }
        return text_response(
            200, "text/plain; charset=utf-8",
            format_packing(jobs::packing_of(*snap),
                           "vsl sample " + std::to_string(id) + ": " + sample->name));
    }
    return json_response(
        200, {{"id", sample->id},
              {"job_id", sample->job_id ? json(*sample->job_id) : json()},
              {"name", sample->name},
              {"created_ms", sample->created_ms},
              {"metadata", parse_json_text(sample->metadata_json)},
              {"packing_bytes", sample->packing.size()},
              {"packing_url", "/api/samples/" + std::to_string(id) + "?format=packing"}});
}

} // namespace vsl::service
