#include "service/http/api_handlers.hpp"

#include "jobs/json_text.hpp"

#include <algorithm>
#include <cstdio>
#include <semaphore>

namespace vsl::service::api_detail {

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

std::int64_t path_id(const Request& r, const std::string& key) {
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
            {"snapshots", j.snapshots},
            {"has_sample", j.has_sample},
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
    // Two large bodies parsed at once at most: each takes a multiple of its size while it is
    // parsed and read into a spec, and 16 writer threads at 32 MB each would not fit.
    static std::counting_semaphore<2> large_parses{2};
    const bool large = r.body.size() > (1u << 20);
    if (large) large_parses.acquire();
    struct Release {
        bool held;
        ~Release() {
            if (held) large_parses.release();
        }
    } release{large};
    try {
        return jobs::parse_json_text(r.body);
    } catch (const jobs::JsonTextError& e) {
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

namespace {

/// FNV-1a of the request's method, path, query and body: stable across builds and processes.
std::string request_fingerprint(const Request& r) {
    std::uint64_t h = 1469598103934665603ULL;
    const auto mix = [&h](std::string_view s) {
        for (const unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
        h = (h ^ 0xff) * 1099511628211ULL; // a separator no byte of a field equals
    };
    mix(r.method);
    mix(r.path);
    for (const auto& [k, v] : r.query) {
        mix(k);
        mix(v);
    }
    mix(r.body);
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
    return text;
}

} // namespace

Response idempotent(db::Store& store, const Request& r, const std::string& route,
                    const std::function<Response()>& make) {
    const auto key = r.header("Idempotency-Key");
    if (!key) return make();
    const bool printable = std::all_of(key->begin(), key->end(),
                                       [](unsigned char c) { return c >= 0x21 && c < 0x7f; });
    if (key->empty() || key->size() > 200 || !printable)
        throw ApiError::bad_field("Idempotency-Key",
                                  "must be 1 to 200 printable ASCII characters without spaces");
    const std::string fingerprint = request_fingerprint(r);
    auto tx = store.transaction(); // one writer at a time: two retries at once make one job
    if (auto first = store.find_answer(route, *key)) {
        if (first->request != fingerprint)
            throw ApiError(422, "idempotency_key_reused",
                           "the Idempotency-Key was used before for another request; use a new "
                           "key for each new request",
                           {{"Idempotency-Key", "was used for another request"}});
        Response res = text_response(first->status, "application/json", first->response);
        if (first->location) res.headers["Location"] = *first->location;
        res.headers["Idempotent-Replayed"] = "true";
        return res;
    }
    Response res = make();
    if (res.status >= 200 && res.status < 300) {
        std::optional<std::string> location;
        if (auto it = res.headers.find("Location"); it != res.headers.end()) location = it->second;
        store.put_answer(route, *key, {fingerprint, res.status, res.body, location});
    }
    tx.commit();
    return res;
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

} // namespace vsl::service::api_detail
