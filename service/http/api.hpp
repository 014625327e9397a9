#pragma once
// The REST API as plain functions from Request to Response (no sockets): jobs, series, samples,
// references, comparisons, health and the OpenAPI document. http_server.cpp puts it on a port.
#include "db/group_commit.hpp"

#include "service/http/router.hpp"
#include "service/queue/store_pool.hpp"
#include <atomic>

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vsl::service {

inline constexpr const char* service_version = "0.1.0";
inline constexpr const char* session_cookie = "vsl_session";

struct ApiOptions {
    std::string db_path = "vsl.db";
    /// When set, write routes need "Authorization: Bearer <token>".
    std::optional<std::string> token{};
    /// The supervisor's status for /api/health (null when absent).
    std::function<nlohmann::json()> workers_status{};
    /// The executors a job may name ("local" always; "slurm" while the service runs the Slurm
    /// executor) and the one it gets when it names none (`vsl serve --executor`).
    std::vector<std::string> executors{"local"};
    std::string default_executor = "local";
    /// The Slurm executor's status for /api/health (absent: no Slurm executor).
    std::function<nlohmann::json()> slurm_status{};
    std::size_t max_spec_bytes = 32u << 20;     ///< POST /api/jobs body
    std::size_t max_csv_bytes = 16u << 20;      ///< POST /api/references body
    std::size_t max_series_values = 20'000'000; ///< numbers in one series answer
    /// How the request threads open the database: `vsl serve` creates it once, up front, and
    /// sets create false (a deleted file is not silently made anew), and its quota.
    db::ConnectionOptions database{};
    /// Why the database file is no longer the one the service opened (deleted, replaced);
    /// while it says so, writes get a 503 and /api/health fails. Empty: never asked.
    std::function<std::optional<std::string>()> database_problem{};
};

class Api {
  public:
    explicit Api(ApiOptions options);
    ~Api();
    Api(const Api&) = delete;
    Api& operator=(const Api&) = delete;

    /// Answers one request; never throws (failures come back in the one error shape).
    /// By value: a request's body (up to 32 MB) is moved along, not copied.
    Response handle(Request request) const;
    /// A GET carrying ?token=TOKEN (the URL `vsl serve` prints when it needs the token): a 303
    /// to the same path that sets the session cookie (HttpOnly, SameSite=Strict), or a 401 for
    /// a wrong token (an HTML page with a sign-in box for a browser's navigation, which accepts
    /// text/html; the error shape under /api/ and for any other client). std::nullopt
    /// for any other request.
    std::optional<Response> session_login(const Request& request) const;
    /// A request's head, before its body of `body_bytes` is read: the route exists and takes
    /// such a body, and the request passes the route's guard (token, origin, media type). The
    /// refusal, or std::nullopt.
    std::optional<Response> admit(const Request& head, std::uint64_t body_bytes) const;
    const Router& router() const noexcept { return router_; }
    const ApiOptions& options() const noexcept { return options_; }

  private:
    struct Handlers;
    /// The auth check, the media type and origin checks of a route.
    void guard(const Route& route, const Request& r) const;

    ApiOptions options_;
    std::string session_; ///< the session cookie's value (random, of this process)
    mutable StorePool stores_;
    /// The process's writes to the store, one transaction at a time: POST /api/jobs hands its
    /// insert in and the other write routes hold its lock while they run.
    mutable db::GroupCommit writes_;
    /// When a write last found the disk full (steady-clock ns; 0: not since the last success):
    /// /api/health reports "degraded" until a write succeeds again.
    mutable std::atomic<long long> disk_full_since_{0};
    std::unique_ptr<Handlers> handlers_;
    Router router_;
};

/// The OpenAPI 3 document of the routes (GET /api/openapi.json).
const nlohmann::json& openapi_document();

/// A query or path value as an integer; ApiError (400, naming `field`) when it is not one.
std::int64_t parse_int(const std::string& field, const std::string& text);

} // namespace vsl::service
