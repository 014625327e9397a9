#include "service/http/api.hpp"

#include "jobs/spec.hpp"
#include "service/http/api_handlers.hpp"
#include "service/http/auth.hpp"
#include "service/http/request_guard.hpp"

#include <algorithm>
#include <charconv>
#include <mutex>

namespace vsl::service {

using namespace api_detail;
using nlohmann::json;

std::int64_t parse_int(const std::string& field, const std::string& text) {
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || p != text.data() + text.size())
        throw ApiError::bad_field(field, "'" + text.substr(0, 40) + "' is not an integer");
    return v;
}

namespace {

const char* placeholder_page = R"html(<!doctype html>
<html><head><meta charset="utf-8"><title>vsl — virtual soil laboratory</title></head>
<body><h1>Virtual soil laboratory</h1>
<p>The web page is not built yet (no <code>web/index.html</code>). The REST API is served here:
see <a href="/api/openapi.json">/api/openapi.json</a>, <a href="/api/jobs">/api/jobs</a>,
<a href="/api/health">/api/health</a>.</p></body></html>
)html";

// A page's URL with a wrong token: what went wrong, and a box to paste the token again.
const char* wrong_token_page = R"html(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width">
<link rel="icon" href="data:,">
<title>Not signed in: virtual soil laboratory</title></head>
<body><main><h1>Not signed in</h1>
<p>The token in the URL is not this service's. Open the URL that <code>vsl serve</code> printed
when it started, or paste the token from the file <code>DB.token</code> beside the database.</p>
<form method="get" action="/"><label for="token">token</label>
<input id="token" name="token" type="password" autocomplete="off" required>
<button type="submit">Sign in</button></form>
<p><a href="/">Open the page read-only</a></p></main></body></html>
)html";

} // namespace

Response Api::Handlers::health(const Request&) const {
    if (options.database_problem)
        if (auto why = options.database_problem())
            return json_response(503, {{"status", "failing"},
                                       {"problem", *why + "; nothing is acknowledged until the "
                                                          "service is restarted on its database"},
                                       {"database", options.db_path}});
    const bool full = disk_full_since.load() != 0;
    auto store = stores.acquire();
    json counts = json::object();
    for (const auto& [state, n] : store->count_jobs_by_state())
        counts[std::string(db::to_string(state))] = n;
    return json_response(
        200, {{"status", full ? "degraded" : "ok"},
              {"problem", full ? json("the disk of the database is full: writes get 507 until "
                                      "space is freed")
                               : json(nullptr)},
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

Response Api::Handlers::kinds(const Request&) const {
    return json_response(200, {{"kinds", jobs::job_kinds()}});
}

/// ApiError naming `executor` unless this service runs that executor.
void Api::Handlers::check_executor(const std::string& executor) const {
    if (std::find(options.executors.begin(), options.executors.end(), executor) !=
        options.executors.end())
        return;
    std::string list;
    for (const auto& e : options.executors) list += (list.empty() ? "" : ", ") + e;
    throw ApiError::bad_field("executor", "'" + executor.substr(0, 40) +
                                              "' is not an executor of this service (it runs: " +
                                              list + "; `vsl serve --executor slurm` adds slurm)");
}

Response Api::Handlers::openapi(const Request&) const {
    return json_response(200, openapi_document());
}

Response Api::Handlers::index(const Request&) const {
    return text_response(200, "text/html; charset=utf-8", placeholder_page);
}

Api::Api(ApiOptions options)
    : options_(std::move(options)), session_(random_hex(32)),
      stores_(options_.db_path, options_.database), writes_(options_.db_path, options_.database),
      handlers_(
          std::make_unique<Handlers>(Handlers{options_, stores_, writes_, disk_full_since_})) {
    Handlers& h = *handlers_;
    auto add = [&](std::string method, std::string pattern,
                   Response (Handlers::*fn)(const Request&) const, bool batched = false,
                   std::size_t max_body = 0) {
        const bool write = method != "GET";
        router_.add({std::move(method), std::move(pattern),
                     [&h, fn](const Request& r) { return (h.*fn)(r); }, write, batched, max_body});
    };
    add("GET", "/", &Handlers::index);
    add("GET", "/api/health", &Handlers::health);
    add("GET", "/api/openapi.json", &Handlers::openapi);
    add("GET", "/api/kinds", &Handlers::kinds);
    add("POST", "/api/jobs", &Handlers::submit_job, true, options_.max_spec_bytes);
    add("GET", "/api/jobs", &Handlers::list_jobs);
    add("GET", "/api/jobs/{id}", &Handlers::get_job);
    add("DELETE", "/api/jobs/{id}", &Handlers::cancel_job);
    add("GET", "/api/jobs/{id}/series", &Handlers::job_series);
    add("GET", "/api/jobs/{id}/snapshot", &Handlers::job_snapshot);
    add("GET", "/api/jobs/{id}/snapshots", &Handlers::job_snapshots);
    add("GET", "/api/jobs/{id}/snapshots/{index}", &Handlers::job_snapshot_at);
    add("GET", "/api/jobs/{id}/snapshots/{index}/fabric", &Handlers::job_fabric);
    add("POST", "/api/campaigns", &Handlers::submit_campaign, false, options_.max_spec_bytes);
    add("GET", "/api/campaigns", &Handlers::list_campaigns);
    add("GET", "/api/campaigns/{id}", &Handlers::get_campaign);
    add("DELETE", "/api/campaigns/{id}", &Handlers::cancel_campaign_jobs);
    add("GET", "/api/samples/{id}", &Handlers::get_sample);
    add("POST", "/api/references", &Handlers::post_reference, false, options_.max_csv_bytes);
    add("GET", "/api/references", &Handlers::list_references);
    add("GET", "/api/references/{id}", &Handlers::get_reference);
    add("DELETE", "/api/references/{id}", &Handlers::delete_reference);
    add("GET", "/api/compare", &Handlers::compare);
}

Api::~Api() = default;

void Api::guard(const Route& route, const Request& r) const {
    if (!options_.token) check_loopback_host_header(r); // the DNS rebinding of a page
    if (!route.write) return;
    check_same_origin(r);
    if (route.method == "POST")
        check_content_type(r, route.pattern == "/api/references" ? "text/csv" : "application/json");
    if (!options_.token) return;
    const std::string auth = r.header("Authorization").value_or("");
    const std::string prefix = "Bearer ";
    if (auth.rfind(prefix, 0) == 0 &&
        constant_time_equal(auth.substr(prefix.size()), *options_.token))
        return;
    const auto cookie = cookie_value(r, session_cookie);
    if (cookie && constant_time_equal(*cookie, session_)) return;
    throw ApiError(401, "unauthorized",
                   "this server is not on a loopback address: write requests need "
                   "'Authorization: Bearer <token>' (the token is in the file " +
                       token_path(options_.db_path) +
                       " on the server), or the page opened from the URL the service printed");
}

Response Api::handle(Request request) const {
    // SQLite lets one connection write, and the others' busy handler sleeps (1, 2, 5 ... 100 ms,
    // and again), so 32 threads that met at its lock waited far longer than the writes take (up
    // to 1.8 s in bench/service_load.sh): the write routes take the group commit's lock instead,
    // after the checks (a refused request waits for none). Reads take no lock.
    std::unique_lock<std::mutex> writing(writes_.lock(), std::defer_lock);
    bool write = false;
    Response res = router_.dispatch(
        std::move(request), [this, &writing, &write](const Route& route, const Request& r) {
            guard(route, r);
            write = route.write;
            if (!write) return;
            // The file the service opened is the truth: after it is deleted or replaced, a
            // write would be acknowledged into a file nobody will read again.
            if (options_.database_problem)
                if (auto why = options_.database_problem())
                    throw ApiError(503, "database_unavailable",
                                   *why + "; nothing is acknowledged until the service is "
                                          "restarted on its database");
            if (!route.batched) writing.lock();
        });
    if (res.status == 401) res.headers["WWW-Authenticate"] = "Bearer";
    if (res.status == 507)
        disk_full_since_ = std::chrono::steady_clock::now().time_since_epoch().count() | 1;
    else if (write && res.status < 500)
        disk_full_since_ = 0;
    return res;
}

std::optional<Response> Api::admit(const Request& head, std::uint64_t body_bytes) const {
    auto res = router_.admit(head, body_bytes,
                             [this](const Route& route, const Request& r) { guard(route, r); });
    if (res && res->status == 401) res->headers["WWW-Authenticate"] = "Bearer";
    return res;
}

std::optional<Response> Api::session_login(const Request& r) const {
    const auto given = r.query_value("token");
    if (r.method != "GET" || !given || !options_.token) return std::nullopt;
    if (!constant_time_equal(*given, *options_.token)) {
        // The one error shape for the API and for a script (the page's sign-in box asks for
        // JSON); a person who opened the printed URL in a browser gets a page.
        const std::string accept = r.header("accept").value_or("");
        if (r.path.rfind("/api/", 0) == 0 || accept.find("text/html") == std::string::npos)
            return error_response(401, "unauthorized",
                                  "the token in the URL is not this service's");
        Response res = text_response(401, "text/html; charset=utf-8", wrong_token_page);
        res.headers["Cache-Control"] = "no-store";
        return res;
    }
    Response res = text_response(303, "text/plain; charset=utf-8", "signed in\n");
    res.headers["Location"] = r.path;
    res.headers["Set-Cookie"] =
        std::string(session_cookie) + "=" + session_ + "; HttpOnly; SameSite=Strict; Path=/";
    res.headers["Cache-Control"] = "no-store";
    return res;
}

} // namespace vsl::service
