// The connection-level probes of issue 22 against the real `vsl serve`: a port in use, bursts of
// connections, slow clients, foreign pages, retries, file modes, and the page off loopback.
#include "abuse/abuse_fixtures.hpp"

#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <atomic>
#include <thread>

using namespace vsl::service::test;
using nlohmann::json;

namespace {

/// POST with extra headers, through a fresh connection.
Reply post_with(int port, const std::string& path, const std::string& body, const std::string& type,
                const httplib::Headers& headers) {
    httplib::Client cli("127.0.0.1", port);
    cli.set_read_timeout(std::chrono::seconds(30));
    auto res = cli.Post(path.c_str(), headers, body, type.c_str());
    REQUIRE(res);
    Reply r;
    r.status = res->status;
    r.text = res->body;
    r.content_type = res->get_header_value("Content-Type");
    if (r.content_type.find("json") != std::string::npos) r.body = json::parse(r.text);
    return r;
}

int mode_of(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 ? static_cast<int>(st.st_mode & 0777) : -1;
}

} // namespace

TEST_CASE("a second vsl serve on a port in use refuses to start, naming the port",
          "[abuse][service]") {
    ServeProcess first;
    TempDir dir;
    const Run second =
        run_vsl(dir, "serve --db other.db --workers 0 --port " + std::to_string(first.port()));
    CHECK(second.code == 1);
    CHECK(second.err.find("cannot listen on 127.0.0.1:" + std::to_string(first.port())) !=
          std::string::npos);
    // every request still reaches the first server and its database
    Client c = first.client();
    for (int i = 0; i < 20; ++i) CHECK(c.get("/api/health").body.at("database") == first.db_path());
    first.check_still_well();
}

TEST_CASE("64 clients without keep-alive: every connection is answered", "[abuse][service]") {
    ServeProcess serve;
    std::atomic<int> answered{0}, failed{0};
    std::vector<std::thread> clients;
    for (int t = 0; t < 64; ++t)
        clients.emplace_back([&] {
            for (int i = 0; i < 10; ++i) {
                httplib::Client cli("127.0.0.1", serve.port());
                cli.set_keep_alive(false);
                cli.set_read_timeout(std::chrono::seconds(30));
                auto res =
                    cli.Post("/api/jobs?dry_run=true", small_spec().dump(), "application/json");
                (res && res->status == 200 ? answered : failed)++;
            }
        });
    for (auto& t : clients) t.join();
    CHECK(failed == 0);
    CHECK(answered == 640);
    serve.check_still_well();
}

TEST_CASE("40 clients that send a header line every second cannot stall /api/health",
          "[abuse][service]") {
    ServeProcess serve;
    std::vector<std::unique_ptr<RawConnection>> slow;
    for (int i = 0; i < 40; ++i) {
        slow.push_back(std::make_unique<RawConnection>(serve.port()));
        REQUIRE(slow.back()->connected());
        REQUIRE(slow.back()->send("GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n"));
    }
    std::atomic<bool> stop{false};
    std::thread dribble([&] {
        while (!stop) {
            for (auto& s : slow) s->send("X-Slow: 1\r\n");
            for (int i = 0; i < 10 && !stop; ++i)
                std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
    });
    // Answered while all 40 still hold their connections half-sent (more than the request
    // threads there are): with one thread per connection it would wait for them to give up.
    Client c = serve.client();
    for (int i = 0; i < 5; ++i) CHECK(c.get("/api/health").status == 200);
    int pending = 0;
    for (auto& s : slow) pending += s->answered_yet() ? 0 : 1;
    CHECK(pending == 40);
    stop = true;
    dribble.join();
    // the server ends each of them: a 408 in the error shape once the head is overdue
    for (auto& s : slow) {
        const std::string answer = s->read_all();
        CHECK(raw_status(answer) == 408);
        check_error_shape(raw_body(answer), "request_timeout");
    }
    serve.check_still_well();
}

TEST_CASE("a request head over the limit gets a 431 in the error shape", "[abuse][service]") {
    ServeProcess serve;
    RawConnection raw(serve.port());
    REQUIRE(raw.send("GET /api/health HTTP/1.1\r\nX-Big: " + std::string(64 << 10, 'x')));
    const std::string answer = raw.read_all();
    CHECK(raw_status(answer) == 431);
    check_error_shape(raw_body(answer), "header_too_large");
    serve.check_still_well();
}

TEST_CASE("a page of another site cannot write: JSON or CSV only, no foreign Origin",
          "[abuse][service]") {
    ServeProcess serve;
    const std::string spec = small_spec().dump();
    const Reply plain = post_with(serve.port(), "/api/jobs", spec, "text/plain", {});
    CHECK(plain.status == 415);
    check_error_shape(plain.body, "unsupported_media_type");
    // the README's old `curl -d @spec.json`: a form body
    const Reply form =
        post_with(serve.port(), "/api/jobs", spec, "application/x-www-form-urlencoded", {});
    CHECK(form.status == 415);
    const Reply csv_as_json =
        post_with(serve.port(), "/api/references?name=r", "a,b\n1,2\n", "application/json", {});
    CHECK(csv_as_json.status == 415);
    const Reply foreign = post_with(serve.port(), "/api/jobs", spec, "application/json",
                                    {{"Origin", "http://evil.example"}});
    CHECK(foreign.status == 403);
    check_error_shape(foreign.body, "forbidden_origin");
    const Reply rebound = post_with(serve.port(), "/api/jobs", spec, "application/json",
                                    {{"Host", "evil.example:" + std::to_string(serve.port())}});
    CHECK(rebound.status == 403);
    check_error_shape(rebound.body, "forbidden_host");
    Client c = serve.client();
    CHECK(c.get("/api/jobs").body.at("total") == 0);
    // the page's own origin, and a spec over 8 KiB as --data-binary sends it, are accepted
    json big = small_spec();
    big["name"] = std::string(150, 'n');
    big["numerics"]["records"] = 60;
    std::string padded = big.dump(4);
    padded += std::string(9000, ' ');
    const Reply own = post_with(serve.port(), "/api/jobs", padded, "application/json",
                                {{"Origin", "http://127.0.0.1:" + std::to_string(serve.port())}});
    CHECK(own.status == 201);
    serve.check_still_well();
}

TEST_CASE("a retried submission with its Idempotency-Key gets the first answer",
          "[abuse][service]") {
    ServeProcess serve;
    const std::string spec = small_spec().dump();
    const Reply a = post_with(serve.port(), "/api/jobs", spec, "application/json",
                              {{"Idempotency-Key", "retry-1"}});
    REQUIRE(a.status == 201);
    const Reply b = post_with(serve.port(), "/api/jobs", spec, "application/json",
                              {{"Idempotency-Key", "retry-1"}});
    CHECK(b.status == 201);
    CHECK(b.body.at("id") == a.body.at("id"));
    const Reply other = post_with(serve.port(), "/api/jobs", spec + " ", "application/json",
                                  {{"Idempotency-Key", "retry-1"}});
    CHECK(other.status == 422);
    check_error_shape(other.body, "idempotency_key_reused");
    json campaign = small_liquefaction_curve();
    const Reply ca = post_with(serve.port(), "/api/campaigns", campaign.dump(), "application/json",
                               {{"Idempotency-Key", "c-1"}});
    REQUIRE(ca.status == 201);
    const Reply cb = post_with(serve.port(), "/api/campaigns", campaign.dump(), "application/json",
                               {{"Idempotency-Key", "c-1"}});
    CHECK(cb.body.at("id") == ca.body.at("id"));
    Client c = serve.client();
    CHECK(c.get("/api/campaigns").body.at("campaigns").size() == 1);
    const std::size_t campaign_jobs = ca.body.at("jobs").size();
    CHECK(cb.body.at("jobs").size() == campaign_jobs);
    CHECK(c.get("/api/jobs").body.at("total") == 1 + campaign_jobs);
    serve.check_still_well();
}

TEST_CASE("the database, its WAL and the token are the owner's only", "[abuse][service]") {
    ServeProcess serve;
    Client c = serve.client();
    REQUIRE(c.post("/api/jobs", small_spec().dump()).status == 201);
    CHECK(mode_of(serve.db_path()) == 0600);
    CHECK(mode_of(serve.db_path() + "-wal") == 0600);
    CHECK(mode_of(serve.db_path() + ".token") == 0600);
}

TEST_CASE("off loopback the printed URL signs the page in with an HttpOnly cookie",
          "[abuse][service]") {
    // --require-token treats this loopback bind as the remote one it stands for
    ServeProcess serve("--require-token");
    const std::string spec = small_spec().dump();
    const Reply anonymous = post_with(serve.port(), "/api/jobs", spec, "application/json", {});
    CHECK(anonymous.status == 401);
    check_error_shape(anonymous.body, "unauthorized");
    const std::string log = serve.stderr_text();
    const auto at = log.find("/?token=");
    REQUIRE(at != std::string::npos);
    const std::string token = log.substr(at + 8, 64);

    httplib::Client cli("127.0.0.1", serve.port());
    auto wrong = cli.Get("/?token=nope");
    REQUIRE(wrong);
    CHECK(wrong->status == 401);
    auto login = cli.Get(("/?token=" + token).c_str());
    REQUIRE(login);
    CHECK(login->status == 303);
    CHECK(login->get_header_value("Location") == "/");
    const std::string cookie = login->get_header_value("Set-Cookie");
    CHECK(cookie.find("HttpOnly") != std::string::npos);
    CHECK(cookie.find("SameSite=Strict") != std::string::npos);
    CHECK(cookie.find(token) == std::string::npos); // the session, not the token
    const std::string session = cookie.substr(0, cookie.find(';'));
    const Reply with_cookie =
        post_with(serve.port(), "/api/jobs", spec, "application/json", {{"Cookie", session}});
    CHECK(with_cookie.status == 201);
    const Reply with_bearer = post_with(serve.port(), "/api/jobs", spec, "application/json",
                                        {{"Authorization", "Bearer " + token}});
    CHECK(with_bearer.status == 201);
    serve.check_still_well();
}
