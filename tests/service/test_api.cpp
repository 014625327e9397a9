// The API's handlers called as functions (no sockets): every error path answers the one error
// shape; submit / list / get / cancel; series as JSON and CSV; references; compare; auth; the
// OpenAPI document lists exactly the routes.
#include "service_fixtures.hpp"

#include "analysis/reference_csv.hpp"
#include "service/http/router.hpp"
#include "service/queue/execution.hpp"
#include "service/queue/submit.hpp"

#include <set>

using namespace vsl::service;
using namespace vsl::analysis;
using namespace vsl::service::test;
using nlohmann::json;

namespace {

Request req(std::string method, std::string path, std::map<std::string, std::string> query = {},
            std::string body = {}) {
    Request r;
    r.method = std::move(method);
    r.path = std::move(path);
    r.query = std::move(query);
    r.body = std::move(body);
    // as a client of the documented API sends them (api.cpp refuses other media types)
    if (r.method == "POST")
        r.headers["Content-Type"] = r.path == "/api/references" ? "text/csv" : "application/json";
    return r;
}

json body_of(const Response& r) {
    return json::parse(r.body);
}

void expect_error(const Response& r, int status, const std::string& code) {
    INFO(r.body);
    CHECK(r.status == status);
    CHECK(r.content_type == "application/json");
    check_error_shape(body_of(r), code);
}

/// A finished job with a series "main" (eps1, q_kPa) written straight into the store.
std::int64_t done_job(vsl::db::Store& store, std::vector<double> eps, std::vector<double> q) {
    const auto id = store.insert_job({.kind = "drained", .spec_json = small_spec().dump()});
    REQUIRE(claim_job(store, id, "test:1"));
    vsl::db::JobResult result;
    result.summary_json = R"({"q_peak_kPa": 1})";
    result.series.push_back({"main", {"eps1", "q_kPa"}, {std::move(eps), std::move(q)}});
    REQUIRE(store.finish_job(id, result));
    return id;
}

std::set<std::string> field_names(const json& body) {
    std::set<std::string> f;
    for (const auto& p : body["error"]["problems"]) f.insert(p["field"].get<std::string>());
    return f;
}

} // namespace

TEST_CASE("every error path answers the one error shape", "[service][api]") {
    TempDir dir;
    ApiOptions options;
    options.db_path = dir.file("t.db");
    options.max_spec_bytes = 4096;
    Api api(options);
    vsl::db::Store store(options.db_path);
    const auto done = done_job(store, {0, 0.01, 0.02}, {0, 50, 80});
    const auto queued = store.insert_job({.kind = "drained", .spec_json = "{}"});

    expect_error(api.handle(req("GET", "/nope")), 404, "not_found");
    expect_error(api.handle(req("GET", "/api/jobs/1/nope")), 404, "not_found");
    {
        const Response r = api.handle(req("PUT", "/api/jobs"));
        expect_error(r, 405, "method_not_allowed");
        CHECK(r.headers.at("Allow").find("POST") != std::string::npos);
    }
    expect_error(api.handle(req("POST", "/api/jobs", {}, "{\"kind\":")), 400, "invalid_json");
    expect_error(api.handle(req("POST", "/api/jobs", {}, "")), 400, "invalid_json");
    expect_error(api.handle(req("POST", "/api/jobs", {}, "[1,2]")), 400, "invalid_spec");
    expect_error(api.handle(req("POST", "/api/jobs", {}, std::string(5000, ' '))), 413,
                 "payload_too_large");
    expect_error(api.handle(req("POST", "/api/jobs", {{"priority", "high"}}, small_spec().dump())),
                 400, "bad_request");
    {
        // every problem at once, each naming its field
        const Response r = api.handle(
            req("POST", "/api/jobs", {},
                R"({"kind":"drained","bogus":1,"axial_strain_max":-1,"sample":{"id":99}})"));
        expect_error(r, 400, "invalid_spec");
        const auto fields = field_names(body_of(r));
        CHECK(fields.count("bogus"));
        CHECK(fields.count("axial_strain_max"));
        CHECK(fields.count("sample.id")); // checked against the store before queuing
    }
    expect_error(
        api.handle(req("POST", "/api/jobs", {}, R"({"kind":"drained","campaign_id":12345})")), 400,
        "invalid_spec");
    expect_error(api.handle(req("GET", "/api/jobs/abc")), 400, "bad_request");
    expect_error(api.handle(req("GET", "/api/jobs/999")), 404, "not_found");
    expect_error(api.handle(req("DELETE", "/api/jobs/999")), 404, "not_found");
    expect_error(api.handle(req("DELETE", "/api/jobs/" + std::to_string(done))), 409, "conflict");
    expect_error(api.handle(req("GET", "/api/jobs", {{"state", "bogus"}})), 400, "bad_request");
    expect_error(api.handle(req("GET", "/api/jobs", {{"kind", "bogus"}})), 400, "bad_request");
    expect_error(api.handle(req("GET", "/api/jobs", {{"limit", "0"}})), 400, "bad_request");
    expect_error(api.handle(req("GET", "/api/jobs", {{"order", "up"}})), 400, "bad_request");
    expect_error(api.handle(req("GET", "/api/jobs/" + std::to_string(queued) + "/series")), 404,
                 "not_found");
    expect_error(api.handle(req("GET", "/api/jobs/" + std::to_string(done) + "/series",
                                {{"x", "eps1"}, {"y", "nope"}})),
                 400, "bad_request");
    expect_error(api.handle(req("GET", "/api/jobs/" + std::to_string(done) + "/series",
                                {{"format", "xml"}})),
                 400, "bad_request");
    expect_error(api.handle(req("GET", "/api/samples/5")), 404, "not_found");
    expect_error(api.handle(req("GET", "/api/samples/5", {{"format", "zip"}})), 400, "bad_request");
    const auto junk = store.insert_sample({.name = "junk", .packing = {1, 2, 3}});
    expect_error(
        api.handle(req("GET", "/api/samples/" + std::to_string(junk), {{"format", "packing"}})),
        422, "unreadable_sample");
    expect_error(api.handle(req("POST", "/api/references", {}, "a,b\n1,2\n")), 400, "bad_request");
    // a name or a column name that is not UTF-8 (JSON holds only UTF-8): 400, not a 500
    expect_error(api.handle(req("POST", "/api/references", {{"name", "lab\xff"}}, "a,b\n1,2\n")),
                 400, "bad_request");
    expect_error(api.handle(req("POST", "/api/references", {{"name", "x"}}, "a\xff,b\n1,2\n")), 400,
                 "invalid_csv");
    {
        const Response r =
            api.handle(req("POST", "/api/references", {{"name", "x"}}, "a,b\n1,zz\n3\n"));
        expect_error(r, 400, "invalid_csv");
        CHECK(body_of(r)["error"]["problems"].size() == 2);
    }
    REQUIRE(api.handle(req("POST", "/api/references", {{"name", "lab"}}, "eps1,q_kPa\n0,0\n1,2\n"))
                .status == 201);
    expect_error(api.handle(req("POST", "/api/references", {{"name", "lab"}}, "eps1\n0\n")), 409,
                 "conflict");
    expect_error(api.handle(req("GET", "/api/references/77")), 404, "not_found");
    expect_error(api.handle(req("DELETE", "/api/references/77")), 404, "not_found");
    {
        const Response r = api.handle(req("GET", "/api/compare"));
        expect_error(r, 400, "bad_request");
        const auto fields = field_names(body_of(r));
        CHECK(fields == std::set<std::string>{"x", "y", "jobs"});
    }
    expect_error(api.handle(req("GET", "/api/compare", {{"refs", "1"}, {"x", "eps1"}, {"y", "q"}})),
                 400, "bad_request");
    expect_error(
        api.handle(req("GET", "/api/compare", {{"jobs", "999"}, {"x", "eps1"}, {"y", "q_kPa"}})),
        404, "not_found");
    expect_error(api.handle(req("GET", "/api/compare",
                                {{"jobs", std::to_string(done)},
                                 {"refs", "1"},
                                 {"x", "eps1"},
                                 {"y", "q_kPa"},
                                 {"reference", "ref:5"}})),
                 400, "bad_request");
    // a reference whose x range misses the job's: nothing to compare on
    REQUIRE(api.handle(req("POST", "/api/references", {{"name", "far"}}, "eps1,q_kPa\n5,0\n6,1\n"))
                .status == 201);
    expect_error(
        api.handle(
            req("GET", "/api/compare",
                {{"jobs", std::to_string(done)}, {"refs", "2"}, {"x", "eps1"}, {"y", "q_kPa"}})),
        422, "cannot_compare");
}

TEST_CASE("a handler that throws gives a clean 500 in the error shape", "[service][api]") {
    Router router;
    router.add(
        {"GET", "/boom", [](const Request&) -> Response { throw std::runtime_error("kaboom"); }});
    router.add({"GET", "/odd", [](const Request&) -> Response { throw 42; }});
    const Response a = router.dispatch(req("GET", "/boom"));
    expect_error(a, 500, "internal");
    CHECK(body_of(a)["error"]["message"].get<std::string>().find("kaboom") != std::string::npos);
    expect_error(router.dispatch(req("GET", "/odd")), 500, "internal");
}

TEST_CASE("write routes need the bearer token when one is required", "[service][api][auth]") {
    TempDir dir;
    ApiOptions options;
    options.db_path = dir.file("t.db");
    options.token = "0123456789abcdef0123456789abcdef";
    Api api(options);
    const Response no = api.handle(req("POST", "/api/jobs", {}, small_spec().dump()));
    expect_error(no, 401, "unauthorized");
    CHECK(no.headers.at("WWW-Authenticate") == "Bearer");
    Request wrong = req("POST", "/api/jobs", {}, small_spec().dump());
    wrong.headers["Authorization"] = "Bearer 0123456789abcdef0123456789abcdeX";
    expect_error(api.handle(wrong), 401, "unauthorized");
    expect_error(api.handle(req("DELETE", "/api/jobs/1")), 401, "unauthorized");
    Request right = req("POST", "/api/jobs", {}, small_spec().dump());
    right.headers["authorization"] = "Bearer " + *options.token; // header names: any case
    CHECK(api.handle(right).status == 201);
    CHECK(api.handle(req("GET", "/api/jobs")).status == 200); // reads stay open
}

TEST_CASE("a URL's token signs in, a wrong one says so in the form its reader reads",
          "[service][api][auth]") {
    TempDir dir;
    ApiOptions options;
    options.db_path = dir.file("t.db");
    options.token = "0123456789abcdef0123456789abcdef";
    Api api(options);
    Request right = req("GET", "/");
    right.query["token"] = *options.token;
    const auto in = api.session_login(right);
    REQUIRE(in);
    CHECK(in->status == 303);
    CHECK(in->headers.at("Set-Cookie").find("HttpOnly") != std::string::npos);
    Request page = req("GET", "/");
    page.query["token"] = "not-the-token";
    page.headers["Accept"] = "text/html,application/xhtml+xml,*/*;q=0.8"; // a browser's
    const auto out = api.session_login(page);
    REQUIRE(out);
    CHECK(out->status == 401);
    CHECK(out->content_type.rfind("text/html", 0) == 0);
    CHECK(out->body.find("not this service's") != std::string::npos);
    CHECK(out->body.find("name=\"token\"") != std::string::npos); // a box to try again
    CHECK(out->headers.count("Set-Cookie") == 0);
    Request script = req("GET", "/"); // curl, or the page's own fetch
    script.query["token"] = "not-the-token";
    expect_error(*api.session_login(script), 401, "unauthorized");
    Request api_url = req("GET", "/api/jobs");
    api_url.query["token"] = "not-the-token";
    expect_error(*api.session_login(api_url), 401, "unauthorized");
    CHECK_FALSE(api.session_login(req("GET", "/"))); // no token: not a sign-in
}

TEST_CASE("the OpenAPI document lists every route and only those", "[service][api][openapi]") {
    TempDir dir;
    Api api({.db_path = dir.file("t.db")});
    const json doc = body_of(api.handle(req("GET", "/api/openapi.json")));
    REQUIRE(doc.at("openapi").get<std::string>().rfind("3.", 0) == 0);
    std::set<std::pair<std::string, std::string>> routes, documented;
    for (const Route& r : api.router().routes()) {
        std::string m = r.method;
        for (char& c : m) c = static_cast<char>(std::tolower(c));
        routes.insert({r.pattern, m});
    }
    for (const auto& [path, item] : doc.at("paths").items())
        for (const auto& [method, op] : item.items())
            if (method != "parameters") {
                documented.insert({path, method});
                CHECK(op.contains("responses"));
            }
    CHECK(routes == documented);
    // every $ref points at something that exists
    std::function<void(const json&)> walk = [&](const json& j) {
        if (j.is_object()) {
            if (j.contains("$ref")) {
                const std::string ref = j["$ref"];
                REQUIRE(ref.rfind("#/", 0) == 0);
                CHECK(doc.contains(json::json_pointer(ref.substr(1))));
            }
            for (const auto& [k, v] : j.items()) walk(v);
        } else if (j.is_array()) {
            for (const auto& v : j) walk(v);
        }
    };
    walk(doc);
}

TEST_CASE("submit, list with filters and pages, get and cancel", "[service][api]") {
    TempDir dir;
    Api api({.db_path = dir.file("t.db")});
    std::vector<std::int64_t> ids;
    for (int i = 0; i < 5; ++i) {
        const Response r = api.handle(
            req("POST", "/api/jobs", {{"priority", std::to_string(i)}}, small_spec().dump()));
        REQUIRE(r.status == 201);
        const json b = body_of(r);
        CHECK(b["state"] == "queued");
        CHECK(r.headers.at("Location") == "/api/jobs/" + std::to_string(b["id"].get<int>()));
        CHECK(b["spec"]["numerics"].contains("checkpoint_every_s")); // canonical: defaults in
        ids.push_back(b["id"]);
    }
    json page = body_of(api.handle(req("GET", "/api/jobs", {{"limit", "2"}, {"offset", "1"}})));
    CHECK(page["total"] == 5);
    REQUIRE(page["jobs"].size() == 2);
    CHECK(page["jobs"][0]["id"] == ids[1]);
    page = body_of(api.handle(req("GET", "/api/jobs", {{"order", "desc"}, {"limit", "1"}})));
    CHECK(page["jobs"][0]["id"] == ids[4]);

    // cancel a queued job: at once
    const Response c = api.handle(req("DELETE", "/api/jobs/" + std::to_string(ids[0])));
    CHECK(c.status == 200);
    CHECK(body_of(c)["state"] == "cancelled");
    page = body_of(api.handle(req("GET", "/api/jobs", {{"state", "queued,running"}})));
    CHECK(page["total"] == 4);
    page =
        body_of(api.handle(req("GET", "/api/jobs", {{"state", "cancelled"}, {"kind", "drained"}})));
    REQUIRE(page["total"] == 1);
    CHECK(page["jobs"][0]["id"] == ids[0]);

    // a running job is asked to stop
    vsl::db::Store store(api.options().db_path);
    const auto claimed = store.claim_next_job("test:1");
    REQUIRE(claimed);
    CHECK(claimed->id == ids[4]); // highest priority first
    const Response cr = api.handle(req("DELETE", "/api/jobs/" + std::to_string(claimed->id)));
    CHECK(cr.status == 202);
    CHECK(store.cancel_requested(claimed->id));

    const json detail = body_of(api.handle(req("GET", "/api/jobs/" + std::to_string(ids[1]))));
    CHECK(detail["spec"]["kind"] == "drained");
    CHECK(detail["summary"].is_null());
    CHECK(detail["series"].empty());

    // campaigns: the spec may name one; the list filters on it
    const auto campaign = store.insert_campaign({.kind = "sweep"});
    json spec = small_spec();
    spec["campaign_id"] = campaign;
    REQUIRE(api.handle(req("POST", "/api/jobs", {}, spec.dump())).status == 201);
    page = body_of(api.handle(req("GET", "/api/jobs", {{"campaign", std::to_string(campaign)}})));
    CHECK(page["total"] == 1);
}

TEST_CASE("dry_run checks a job or a campaign as a submission would, and queues nothing",
          "[service][api]") {
    TempDir dir;
    Api api({.db_path = dir.file("t.db")});
    json spec = small_spec();
    spec["name"] = "dense at 300 kPa";
    const Response ok = api.handle(req("POST", "/api/jobs", {{"dry_run", "true"}}, spec.dump()));
    REQUIRE(ok.status == 200);
    CHECK(body_of(ok)["valid"] == true);
    CHECK(body_of(ok)["spec"]["numerics"].contains("checkpoint_every_s"));

    json bad = small_spec();
    bad["axial_strain_max"] = -1;
    const Response no = api.handle(req("POST", "/api/jobs", {{"dry_run", "1"}}, bad.dump()));
    const Response submitted = api.handle(req("POST", "/api/jobs", {}, bad.dump()));
    expect_error(no, 400, "invalid_spec");
    CHECK(body_of(no)["error"]["problems"] == body_of(submitted)["error"]["problems"]);
    expect_error(api.handle(req("POST", "/api/jobs", {{"dry_run", "maybe"}}, spec.dump())), 400,
                 "bad_request");

    const Response c = api.handle(
        req("POST", "/api/campaigns", {{"dry_run", "true"}}, small_liquefaction_curve().dump()));
    REQUIRE(c.status == 200);
    const json plan = body_of(c);
    const auto amplitudes = small_liquefaction_curve()["amplitudes"].size();
    const auto seeds = small_liquefaction_curve()["seeds"].size();
    CHECK(plan["jobs"] == seeds * (1 + amplitudes)); // a generation per seed, then its tests

    vsl::db::Store store(api.options().db_path);
    CHECK(store.count_jobs({}) == 0);
    CHECK(store.list_campaigns(0, 10).empty());

    // the name of a queued job is in the list, so the page needs no request per job
    REQUIRE(api.handle(req("POST", "/api/jobs", {}, spec.dump())).status == 201);
    const json page = body_of(api.handle(req("GET", "/api/jobs")));
    CHECK(page["jobs"][0]["name"] == "dense at 300 kPa");
}

TEST_CASE("series as JSON and CSV, references, compare", "[service][api]") {
    TempDir dir;
    Api api({.db_path = dir.file("t.db")});
    vsl::db::Store store(api.options().db_path);
    std::vector<double> eps, q, q2;
    for (int i = 0; i <= 100; ++i) {
        eps.push_back(i * 1e-3);
        q.push_back(1000 * std::sin(i * 0.02) + 0.1); // peak inside the range
        q2.push_back(1.1 * q.back());
    }
    const auto a = done_job(store, eps, q);
    const auto b = done_job(store, eps, q2);
    const std::string base = "/api/jobs/" + std::to_string(a) + "/series";

    const json s = body_of(api.handle(req("GET", base, {{"x", "eps1"}, {"y", "q_kPa"}})));
    CHECK(s["columns"] == json({"eps1", "q_kPa"}));
    CHECK(s["rows"] == 101);
    CHECK(s["data"][1].get<std::vector<double>>() == q); // bit for bit through JSON

    const Response csv = api.handle(req("GET", base, {{"format", "csv"}, {"stride", "50"}}));
    CHECK(csv.content_type == "text/csv");
    CHECK(csv.body.rfind("eps1,q_kPa\n0,0.1\n", 0) == 0);
    CHECK(std::count(csv.body.begin(), csv.body.end(), '\n') == 1 + 3);
    Request accept = req("GET", base, {{"columns", "q_kPa"}, {"begin", "100"}});
    accept.headers["Accept"] = "text/csv";
    const Response one = api.handle(accept);
    CHECK(one.content_type == "text/csv");
    CHECK(one.body.rfind("q_kPa\n", 0) == 0);

    // a reference made of the job's own curve, with units in the header
    const std::string ref_csv = format_csv({"eps1", "q_kPa"}, {eps, q}, {"-", "kPa"});
    const Response up = api.handle(req("POST", "/api/references", {{"name", "same"}}, ref_csv));
    REQUIRE(up.status == 201);
    const json ref = body_of(up);
    CHECK(ref["units"] == json({{"eps1", "-"}, {"q_kPa", "kPa"}}));
    CHECK(ref["rows"] == 101);
    const json got =
        body_of(api.handle(req("GET", "/api/references/" + std::to_string(ref["id"].get<int>()))));
    CHECK(got["data"][1].get<std::vector<double>>() == q);
    CHECK(body_of(api.handle(req("GET", "/api/references")))["references"].size() == 1);

    const json cmp = body_of(api.handle(req("GET", "/api/compare",
                                            {{"jobs", std::to_string(a) + "," + std::to_string(b)},
                                             {"refs", std::to_string(ref["id"].get<int>())},
                                             {"x", "eps1"},
                                             {"y", "q_kPa"},
                                             {"points", "51"}})));
    INFO(cmp.dump());
    REQUIRE(cmp["grid"].size() == 51);
    REQUIRE(cmp["curves"].size() == 3);
    CHECK(cmp["reference"]["type"] == "ref");
    const json& ca = cmp["curves"][0];
    const json& cb = cmp["curves"][1];
    CHECK(ca["rms"].get<double>() == Approx(0).margin(1e-9));
    CHECK(ca["max_abs"].get<double>() == Approx(0).margin(1e-9));
    // b = 1.1 a: its error at the reference's peak is 0.1 of that peak
    const double peak = cmp["curves"][2]["peak"]["y"];
    CHECK(cb["error_at_peak"].get<double>() == Approx(0.1 * peak).epsilon(1e-9));
    CHECK(cb["rms"].get<double>() > 0);
    CHECK(cb["max_abs"].get<double>() >= cb["rms"].get<double>());

    // against job a instead of the reference
    const json cmp2 = body_of(api.handle(req("GET", "/api/compare",
                                             {{"jobs", std::to_string(a) + "," + std::to_string(b)},
                                              {"x", "eps1"},
                                              {"y", "q_kPa"},
                                              {"reference", "job:" + std::to_string(b)}})));
    CHECK(cmp2["curves"][1]["rms"].get<double>() == 0);
    CHECK(cmp2["curves"][0]["error_at_peak"].get<double>() < 0);

    CHECK(api.handle(req("DELETE", "/api/references/" + std::to_string(ref["id"].get<int>())))
              .status == 200);
}

TEST_CASE("samples: metadata as JSON, packing as text", "[service][api]") {
    TempDir dir;
    Api api({.db_path = dir.file("t.db")});
    vsl::db::Store store(api.options().db_path);
    const json gen = json::parse(R"({"kind":"generate","spheres":300,"seed":3,
        "target_porosity":0.38,"p0_kPa":300,"numerics":{"inertial_number":0.01,
        "density_scale":100}})");
    const Response posted = api.handle(req("POST", "/api/jobs", {}, gen.dump()));
    REQUIRE(posted.status == 201);
    const auto job = store.claim_next_job("test:1");
    REQUIRE(job);
    REQUIRE(execute_job(store, *job).outcome == Outcome::done);
    const json detail = body_of(api.handle(req("GET", "/api/jobs/" + std::to_string(job->id))));
    REQUIRE(detail["samples"].size() == 1);
    const std::int64_t sid = detail["samples"][0];
    const json s = body_of(api.handle(req("GET", "/api/samples/" + std::to_string(sid))));
    CHECK(s["job_id"] == job->id);
    CHECK(s["metadata"]["spheres"] == 300);
    CHECK(s["packing_bytes"].get<int>() > 0);
    const Response text =
        api.handle(req("GET", "/api/samples/" + std::to_string(sid), {{"format", "packing"}}));
    CHECK(text.status == 200);
    const auto lines = std::count(text.body.begin(), text.body.end(), '\n');
    CHECK(lines >= 300 + 1); // the cell line and one per sphere (plus comments)

    // a test on that sample is accepted; on a missing one it is not
    json test = small_spec();
    test["sample"] = {{"id", sid}};
    CHECK(api.handle(req("POST", "/api/jobs", {}, test.dump())).status == 201);
    test["sample"] = {{"id", sid + 100}};
    CHECK(api.handle(req("POST", "/api/jobs", {}, test.dump())).status == 400);
}

TEST_CASE("health reports the database and job counts", "[service][api]") {
    TempDir dir;
    Api api({.db_path = dir.file("t.db"), .workers_status = [] {
                 return json{{"configured", 3}};
             }});
    const json h = body_of(api.handle(req("GET", "/api/health")));
    CHECK(h["status"] == "ok");
    CHECK(h["jobs"]["queued"] == 0);
    CHECK(h["workers"]["configured"] == 3);
    CHECK(api.handle(req("GET", "/")).content_type.find("text/html") == 0);
}
