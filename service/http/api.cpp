#include "service/api.hpp"

#include "db/error.hpp"
#include "engine/checkpoint.hpp"
#include "engine/packing_io.hpp"
#include "service/auth.hpp"
#include "service/campaigns.hpp"
#include "service/compare.hpp"
#include "service/reference_csv.hpp"
#include "service/submit.hpp"

#include <algorithm>
#include <charconv>

namespace vsl::service {

using nlohmann::json;

std::int64_t parse_int(const std::string& field, const std::string& text) {
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || p != text.data() + text.size())
        throw ApiError::bad_field(field, "'" + text.substr(0, 40) + "' is not an integer");
    return v;
}

namespace {

std::int64_t int_param(const Request& r, const std::string& key, std::int64_t def, std::int64_t lo,
                       std::int64_t hi) {
    auto v = r.query_value(key);
    if (!v) return def;
    const std::int64_t i = parse_int(key, *v);
    if (i < lo || i > hi)
        throw ApiError::bad_field(key, "must be in [" + std::to_string(lo) + ", " +
                                           std::to_string(hi) + "]");
    return i;
}

bool bool_param(const Request& r, const std::string& key) {
    auto v = r.query_value(key);
    if (!v) return false;
    if (*v == "true" || *v == "1" || v->empty()) return true;
    if (*v == "false" || *v == "0") return false;
    throw ApiError::bad_field(key, "'" + v->substr(0, 40) + "' is not one of true, false, 1, 0");
}

std::int64_t path_id(const Request& r, const std::string& key = "id") {
    return parse_int(key, r.path_params.at(key));
}

json parse_json_text(const std::string& text) {
    if (text.empty()) return json();
    return json::parse(text);
}

/// The name a spec gives its job (null: none), so that lists need not fetch every spec.
json spec_name(const std::string& spec_json) {
    const json spec = json::parse(spec_json, nullptr, false);
    if (spec.is_object() && spec.contains("name") && spec["name"].is_string()) return spec["name"];
    return nullptr;
}

json job_json(const db::JobRow& j) {
    auto opt = [](const auto& v) -> json { return v ? json(*v) : json(nullptr); };
    return {{"id", j.id},
            {"kind", j.kind},
            {"name", spec_name(j.spec_json)},
            {"state", std::string(db::to_string(j.state))},
            {"progress", j.progress},
            {"eta_s", opt(j.eta_s)},
            {"stage", j.stage},
            {"priority", j.priority},
            {"attempts", j.attempts},
            {"worker", opt(j.worker)},
            {"campaign_id", opt(j.campaign_id)},
            {"created_ms", j.created_ms},
            {"started_ms", opt(j.started_ms)},
            {"finished_ms", opt(j.finished_ms)},
            {"updated_ms", j.updated_ms},
            {"error", opt(j.error)},
            {"cancel_requested", j.cancel_requested},
            {"has_checkpoint", j.has_checkpoint},
            {"executor", j.executor},
            {"external_id", opt(j.external_id)}};
}

json reference_info_json(const db::ReferenceInfo& r) {
    return {{"id", r.id},           {"name", r.name},
            {"columns", r.columns}, {"units", parse_json_text(r.units_json)},
            {"rows", r.rows},       {"created_ms", r.created_ms}};
}

bool wants_csv(const Request& r) {
    if (auto f = r.query_value("format")) {
        if (*f == "csv") return true;
        if (*f == "json") return false;
        throw ApiError::bad_field("format", "'" + *f + "' is not one of json, csv");
    }
    const auto accept = r.header("Accept").value_or("");
    return accept.find("text/csv") != std::string::npos;
}

json body_json(const Request& r) {
    try {
        return json::parse(r.body);
    } catch (const json::parse_error& e) {
        throw ApiError(400, "invalid_json", "the body is not JSON: " + std::string(e.what()),
                       {{"", e.what()}});
    }
}

ApiError invalid_spec(const std::string& what, const std::vector<Problem>& problems) {
    return ApiError(400, "invalid_spec",
                    "the " + what + " spec has " + std::to_string(problems.size()) + " problem" +
                        (problems.size() == 1 ? "" : "s"),
                    problems);
}

db::CampaignRow require_campaign(db::Store& store, std::int64_t id) {
    auto row = store.get_campaign(id);
    if (!row) throw ApiError::not_found("no campaign with id " + std::to_string(id));
    return *row;
}

db::JobRow require_job(db::Store& store, std::int64_t id) {
    auto job = store.get_job(id);
    if (!job) throw ApiError::not_found("no job with id " + std::to_string(id));
    return *job;
}

void check_body_size(const Request& r, std::size_t limit) {
    if (r.body.size() > limit)
        throw ApiError(413, "payload_too_large",
                       "the body has " + std::to_string(r.body.size()) + " bytes; the limit is " +
                           std::to_string(limit));
}

/// Columns `wanted` must all be in `have`; ApiError naming `field` otherwise.
void check_columns(const std::vector<std::string>& have, const std::vector<std::string>& wanted,
                   const std::vector<std::string>& fields, const std::string& what) {
    std::vector<Problem> problems;
    for (std::size_t i = 0; i < wanted.size(); ++i) {
        if (std::find(have.begin(), have.end(), wanted[i]) != have.end()) continue;
        std::string list;
        for (const auto& c : have) list += (list.empty() ? "" : ", ") + c;
        problems.push_back(
            {fields[i], what + " has no column '" + wanted[i] + "' (it has: " + list + ")"});
    }
    if (!problems.empty()) throw ApiError::bad_request(problems.front().message, problems);
}

const char* kPlaceholderPage = R"html(<!doctype html>
<html><head><meta charset="utf-8"><title>vsl — virtual soil laboratory</title></head>
<body><h1>Virtual soil laboratory</h1>
<p>The web page is not built yet (no <code>web/index.html</code>). The REST API is served here:
see <a href="/api/openapi.json">/api/openapi.json</a>, <a href="/api/jobs">/api/jobs</a>,
<a href="/api/health">/api/health</a>.</p></body></html>
)html";

} // namespace

struct Api::Handlers {
    const ApiOptions& options;
    StorePool& stores;

    Response health(const Request&) const {
        auto store = stores.acquire();
        json counts = json::object();
        for (auto s : {db::JobState::queued, db::JobState::running, db::JobState::done,
                       db::JobState::failed, db::JobState::cancelled}) {
            db::JobFilter f;
            f.states = {s};
            counts[std::string(db::to_string(s))] = store->count_jobs(f);
        }
        return json_response(
            200, {{"status", "ok"},
                  {"version", service_version},
                  {"database", options.db_path},
                  {"schema_version", store->schema_version()},
                  {"jobs", counts},
                  {"workers", options.workers_status ? options.workers_status() : json(nullptr)},
                  {"executors", options.executors},
                  {"default_executor", options.default_executor},
                  {"slurm", options.slurm_status ? options.slurm_status() : json(nullptr)},
                  {"token_required", options.token.has_value()}});
    }

    Response kinds(const Request&) const {
        return json_response(200, {{"kinds", jobs::job_kinds()}});
    }

    /// ApiError naming `executor` unless this service runs that executor.
    void check_executor(const std::string& executor) const {
        if (std::find(options.executors.begin(), options.executors.end(), executor) !=
            options.executors.end())
            return;
        std::string list;
        for (const auto& e : options.executors) list += (list.empty() ? "" : ", ") + e;
        throw ApiError::bad_field("executor",
                                  "'" + executor.substr(0, 40) +
                                      "' is not an executor of this service (it runs: " + list +
                                      "; `vsl serve --executor slurm` adds slurm)");
    }

    Response submit_job(const Request& r) const {
        check_body_size(r, options.max_spec_bytes);
        const std::int64_t priority = int_param(r, "priority", 0, -1'000'000, 1'000'000);
        const bool dry_run = bool_param(r, "dry_run");
        const std::string executor = r.query_value("executor").value_or(options.default_executor);
        check_executor(executor);
        const json spec = body_json(r);
        auto store = stores.acquire();
        std::vector<Problem> problems;
        Submission s = check_submission(*store, spec, problems);
        s.executor = executor;
        if (!problems.empty()) throw invalid_spec("job", problems);
        if (dry_run)
            return json_response(200, {{"valid", true},
                                       {"kind", s.spec.kind},
                                       {"executor", s.executor},
                                       {"spec", s.canonical}});
        const std::int64_t id = queue_job(*store, s, priority);
        Response res = json_response(201, {{"id", id},
                                           {"state", "queued"},
                                           {"kind", s.spec.kind},
                                           {"executor", s.executor},
                                           {"spec", s.canonical}});
        res.headers["Location"] = "/api/jobs/" + std::to_string(id);
        return res;
    }

    Response list_jobs(const Request& r) const {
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

    Response get_job(const Request& r) const {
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

    Response cancel_job(const Request& r) const {
        const std::int64_t id = path_id(r);
        auto store = stores.acquire();
        auto state = store->request_cancel(id);
        if (!state) {
            const db::JobRow job = require_job(*store, id);
            throw ApiError::conflict("job " + std::to_string(id) + " is already " +
                                     std::string(db::to_string(job.state)));
        }
        const bool now = *state == db::JobState::cancelled;
        return json_response(now ? 200 : 202, {{"id", id},
                                               {"state", std::string(db::to_string(*state))},
                                               {"cancel_requested", true}});
    }

    Response job_series(const Request& r) const {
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

    Response submit_campaign(const Request& r) const {
        check_body_size(r, options.max_spec_bytes);
        const bool dry_run = bool_param(r, "dry_run");
        json spec = body_json(r);
        // One campaign request for a laptop and a cluster: without "executor" it runs where the
        // service runs its jobs by default (`vsl serve --executor`).
        if (spec.is_object()) {
            if (!spec.contains("executor")) spec["executor"] = options.default_executor;
            if (spec["executor"].is_string()) check_executor(spec["executor"].get<std::string>());
        }
        auto store = stores.acquire();
        std::vector<Problem> problems;
        const jobs::CampaignPlan plan = check_campaign(*store, spec, problems);
        if (!problems.empty()) throw invalid_spec("campaign", problems);
        if (dry_run)
            return json_response(200, {{"valid", true},
                                       {"kind", jobs::to_string(plan.kind)},
                                       {"jobs", plan.jobs.size()},
                                       {"spec", plan.canonical}});
        const QueuedCampaign q = queue_campaign(*store, plan);
        Response res = json_response(201, {{"id", q.id},
                                           {"kind", jobs::to_string(plan.kind)},
                                           {"state", "queued"},
                                           {"jobs", q.jobs},
                                           {"spec", plan.canonical}});
        res.headers["Location"] = "/api/campaigns/" + std::to_string(q.id);
        return res;
    }

    Response list_campaigns(const Request& r) const {
        const std::int64_t offset = int_param(r, "offset", 0, 0, INT64_MAX);
        const std::int64_t limit = int_param(r, "limit", 50, 1, 500);
        auto store = stores.acquire();
        json list = json::array();
        for (const db::CampaignRow& row : store->list_campaigns(offset, limit))
            list.push_back(campaign_view(*store, row, false));
        return json_response(200, {{"campaigns", list}, {"offset", offset}, {"limit", limit}});
    }

    Response get_campaign(const Request& r) const {
        auto store = stores.acquire();
        return json_response(200,
                             campaign_view(*store, require_campaign(*store, path_id(r)), true));
    }

    Response cancel_campaign_jobs(const Request& r) const {
        const std::int64_t id = path_id(r);
        auto store = stores.acquire();
        require_campaign(*store, id);
        const std::int64_t asked = cancel_campaign(*store, id);
        return json_response(202, {{"id", id}, {"state", "cancelled"}, {"jobs_cancelled", asked}});
    }

    Response get_sample(const Request& r) const {
        const std::int64_t id = path_id(r);
        const std::string format = r.query_value("format").value_or("json");
        if (format != "json" && format != "packing")
            throw ApiError::bad_field("format", "'" + format + "' is not one of json, packing");
        auto store = stores.acquire();
        auto sample = store->get_sample(id);
        if (!sample) throw ApiError::not_found("no sample with id " + std::to_string(id));
        if (format == "packing") {
            std::optional<Scene> loaded;
            try {
                loaded.emplace(
                    load_checkpoint(std::string(sample->packing.begin(), sample->packing.end())));
            } catch (const std::exception& e) {
                throw ApiError(422, "unreadable_sample",
                               "sample " + std::to_string(id) +
                                   " holds no packing this build can read: " + e.what());
            }
            const Scene& scene = *loaded;
            Packing p;
            p.h = scene.cell.h;
            p.positions = scene.particles.pos;
            p.radii = scene.particles.radius;
            return text_response(
                200, "text/plain; charset=utf-8",
                format_packing(p, "vsl sample " + std::to_string(id) + ": " + sample->name));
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

    Response post_reference(const Request& r) const {
        check_body_size(r, options.max_csv_bytes);
        const auto name = r.query_value("name");
        if (!name || name->empty())
            throw ApiError::bad_field("name", "is required: POST /api/references?name=NAME");
        if (name->size() > 200) throw ApiError::bad_field("name", "is longer than 200 characters");
        std::vector<Problem> problems;
        ReferenceCsv csv = parse_reference_csv(r.body, problems);
        if (!problems.empty())
            throw ApiError(400, "invalid_csv",
                           "the CSV has " +
                               std::string(problems.size() >= max_csv_problems
                                               ? "many problems"
                                               : std::to_string(problems.size()) + " problem(s)"),
                           problems);
        db::NewReference ref;
        ref.name = *name;
        ref.columns = csv.columns;
        json units = json::object();
        for (std::size_t c = 0; c < csv.columns.size(); ++c) units[csv.columns[c]] = csv.units[c];
        ref.units_json = units.dump();
        ref.data = std::move(csv.data);
        auto store = stores.acquire();
        std::int64_t id = 0;
        try {
            id = store->insert_reference(ref);
        } catch (const db::Error& e) {
            if (!e.is_constraint()) throw;
            throw ApiError::conflict("a reference named '" + *name + "' exists already");
        }
        Response res = json_response(201, reference_info_json(store->get_reference(id)->info));
        res.headers["Location"] = "/api/references/" + std::to_string(id);
        return res;
    }

    Response list_references(const Request&) const {
        auto store = stores.acquire();
        json list = json::array();
        for (const auto& info : store->list_references()) list.push_back(reference_info_json(info));
        return json_response(200, {{"references", list}});
    }

    Response get_reference(const Request& r) const {
        const std::int64_t id = path_id(r);
        const bool csv = wants_csv(r);
        auto store = stores.acquire();
        auto ref = store->get_reference(id);
        if (!ref) throw ApiError::not_found("no reference with id " + std::to_string(id));
        if (csv) {
            const json units = parse_json_text(ref->info.units_json);
            std::vector<std::string> u;
            for (const auto& c : ref->info.columns) u.push_back(units.value(c, ""));
            return text_response(200, "text/csv", format_csv(ref->info.columns, ref->data, u));
        }
        json j = reference_info_json(ref->info);
        j["data"] = ref->data;
        return json_response(200, j);
    }

    Response delete_reference(const Request& r) const {
        const std::int64_t id = path_id(r);
        auto store = stores.acquire();
        if (!store->delete_reference(id))
            throw ApiError::not_found("no reference with id " + std::to_string(id));
        return json_response(200, {{"id", id}, {"deleted", true}});
    }

    Response compare(const Request& r) const {
        std::vector<Problem> problems;
        auto ids = [&](const char* key) {
            std::vector<std::int64_t> out;
            if (auto v = r.query_value(key))
                for (const auto& item : split_list(*v)) {
                    try {
                        out.push_back(parse_int(key, item));
                    } catch (const ApiError& e) {
                        problems.push_back(e.problems().front());
                    }
                }
            return out;
        };
        const auto job_ids = ids("jobs");
        const auto ref_ids = ids("refs");
        const auto x = r.query_value("x");
        const auto y = r.query_value("y");
        if (!x || x->empty()) problems.push_back({"x", "is required (a column name, e.g. eps1)"});
        if (!y || y->empty()) problems.push_back({"y", "is required (a column name, e.g. q_kPa)"});
        if (job_ids.empty() && ref_ids.empty())
            problems.push_back({"jobs", "give at least one curve: jobs=1,2 and/or refs=3"});
        if (!problems.empty())
            throw ApiError::bad_request("the comparison is not well specified", problems);
        const std::string series = r.query_value("series").value_or("main");
        const auto points = static_cast<std::size_t>(int_param(r, "points", 200, 2, 100000));

        // The reference curve: "ref:ID" / "job:ID"; default the first reference, else first job.
        std::string ref_type = ref_ids.empty() ? "job" : "ref";
        std::int64_t ref_id = ref_ids.empty() ? job_ids.front() : ref_ids.front();
        if (auto chosen = r.query_value("reference")) {
            const auto colon = chosen->find(':');
            if (colon == std::string::npos ||
                (chosen->substr(0, colon) != "ref" && chosen->substr(0, colon) != "job"))
                throw ApiError::bad_field("reference", "write it as ref:ID or job:ID");
            ref_type = chosen->substr(0, colon);
            ref_id = parse_int("reference", chosen->substr(colon + 1));
            const auto& pool = ref_type == "ref" ? ref_ids : job_ids;
            if (std::find(pool.begin(), pool.end(), ref_id) == pool.end())
                throw ApiError::bad_field(
                    "reference", "must be one of the compared curves (" + *chosen + " is not in " +
                                     (ref_type == "ref" ? "refs" : "jobs") + ")");
        }

        auto store = stores.acquire();
        std::vector<Curve> curves;
        json meta = json::array();
        std::size_t reference = 0;
        for (std::int64_t id : job_ids) {
            const db::JobRow job = require_job(*store, id);
            std::optional<db::SeriesInfo> info;
            for (auto& s : store->series_info(id))
                if (s.name == series) info = s;
            if (!info)
                throw ApiError::not_found("job " + std::to_string(id) + " has no series '" +
                                          series + "' (state " +
                                          std::string(db::to_string(job.state)) + ")");
            check_columns(info->columns, {*x, *y}, {"x", "y"},
                          "job " + std::to_string(id) + " series '" + series + "'");
            auto d = store->read_series(id, series, {*x, *y});
            if (ref_type == "job" && id == ref_id) reference = curves.size();
            curves.push_back({"job " + std::to_string(id), d->data[0], d->data[1]});
            meta.push_back({{"type", "job"}, {"id", id}, {"kind", job.kind}});
        }
        for (std::int64_t id : ref_ids) {
            auto ref = store->get_reference(id);
            if (!ref) throw ApiError::not_found("no reference with id " + std::to_string(id));
            check_columns(ref->info.columns, {*x, *y}, {"x", "y"}, "reference " + ref->info.name);
            auto col = [&](const std::string& c) {
                return ref->data[std::find(ref->info.columns.begin(), ref->info.columns.end(), c) -
                                 ref->info.columns.begin()];
            };
            if (ref_type == "ref" && id == ref_id) reference = curves.size();
            curves.push_back({"ref " + std::to_string(id), col(*x), col(*y)});
            meta.push_back({{"type", "ref"}, {"id", id}, {"name", ref->info.name}});
        }

        Comparison cmp;
        try {
            cmp = compare_curves(curves, reference, points);
        } catch (const std::invalid_argument& e) {
            throw ApiError(422, "cannot_compare", e.what());
        }
        json out_curves = json::array();
        for (std::size_t i = 0; i < curves.size(); ++i) {
            json c = meta[i];
            c["label"] = curves[i].label;
            if (cmp.mode == CompareMode::function) c["y"] = cmp.y[i];
            c["rms"] = cmp.metrics[i].rms;
            c["max_abs"] = cmp.metrics[i].max_abs;
            c["error_at_peak"] = cmp.metrics[i].error_at_peak;
            c["peak"] = {{"x", cmp.metrics[i].peak_x}, {"y", cmp.metrics[i].peak_y}};
            out_curves.push_back(c);
        }
        return json_response(200, {{"x", *x},
                                   {"y", *y},
                                   {"mode", cmp.mode == CompareMode::path ? "path" : "function"},
                                   {"series", series},
                                   {"points", points},
                                   {"reference", {{"type", ref_type}, {"id", ref_id}}},
                                   {"grid", cmp.grid},
                                   {"curves", out_curves}});
    }

    Response openapi(const Request&) const { return json_response(200, openapi_document()); }

    Response index(const Request&) const {
        return text_response(200, "text/html; charset=utf-8", kPlaceholderPage);
    }
};

Api::Api(ApiOptions options)
    : options_(std::move(options)), stores_(options_.db_path),
      handlers_(std::make_unique<Handlers>(Handlers{options_, stores_})) {
    Handlers& h = *handlers_;
    auto add = [&](std::string method, std::string pattern,
                   Response (Handlers::*fn)(const Request&) const) {
        const bool write = method != "GET";
        router_.add({std::move(method), std::move(pattern),
                     [&h, fn](const Request& r) { return (h.*fn)(r); }, write});
    };
    add("GET", "/", &Handlers::index);
    add("GET", "/api/health", &Handlers::health);
    add("GET", "/api/openapi.json", &Handlers::openapi);
    add("GET", "/api/kinds", &Handlers::kinds);
    add("POST", "/api/jobs", &Handlers::submit_job);
    add("GET", "/api/jobs", &Handlers::list_jobs);
    add("GET", "/api/jobs/{id}", &Handlers::get_job);
    add("DELETE", "/api/jobs/{id}", &Handlers::cancel_job);
    add("GET", "/api/jobs/{id}/series", &Handlers::job_series);
    add("POST", "/api/campaigns", &Handlers::submit_campaign);
    add("GET", "/api/campaigns", &Handlers::list_campaigns);
    add("GET", "/api/campaigns/{id}", &Handlers::get_campaign);
    add("DELETE", "/api/campaigns/{id}", &Handlers::cancel_campaign_jobs);
    add("GET", "/api/samples/{id}", &Handlers::get_sample);
    add("POST", "/api/references", &Handlers::post_reference);
    add("GET", "/api/references", &Handlers::list_references);
    add("GET", "/api/references/{id}", &Handlers::get_reference);
    add("DELETE", "/api/references/{id}", &Handlers::delete_reference);
    add("GET", "/api/compare", &Handlers::compare);
}

Api::~Api() = default;

Response Api::handle(const Request& request) const {
    Response res = router_.dispatch(request, [this](const Route& route, const Request& r) {
        if (!route.write || !options_.token) return;
        const std::string auth = r.header("Authorization").value_or("");
        const std::string prefix = "Bearer ";
        if (auth.rfind(prefix, 0) != 0 ||
            !constant_time_equal(auth.substr(prefix.size()), *options_.token))
            throw ApiError(401, "unauthorized",
                           "this server is not on a loopback address: write requests need "
                           "'Authorization: Bearer <token>' (the token is in the file " +
                               token_path(options_.db_path) + " on the server)");
    });
    if (res.status == 401) res.headers["WWW-Authenticate"] = "Bearer";
    return res;
}

} // namespace vsl::service
