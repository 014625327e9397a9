#pragma once
// Shared pieces of the service tests: temporary folders, small job specs, a live service on
// loopback (API + HTTP server + `vsl worker` processes), a JSON HTTP client and polling.
#include "db/store.hpp"
#include "service/http/api.hpp"
#include "service/http/http_server.hpp"
#include "service/queue/adaptive_campaigns.hpp"
#include "service/queue/supervisor.hpp"

#include <catch2/catch.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace vsl::service::test {

using nlohmann::json;

/// The `vsl` binary of this build (the worker processes are `vsl worker`).
inline std::string vsl_binary() {
    return std::string(VSL_BINARY_DIR) + "/vsl";
}

/// A fresh folder, removed with everything in it afterwards.
class TempDir {
  public:
    TempDir() {
        static std::atomic<int> counter{0};
        path_ =
            std::filesystem::temp_directory_path() /
            ("vsl_service_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    std::string file(const std::string& name) const { return (path_ / name).string(); }
    const std::filesystem::path& path() const { return path_; }

  private:
    std::filesystem::path path_;
};

/// What a `vsl` command printed and returned.
struct Run {
    int code = -1;
    std::string out, err;
};

inline std::string slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Runs `vsl ARGS` in `dir` (shell words, already quoted), capturing both streams.
inline Run run_vsl(const TempDir& dir, const std::string& args) {
    const std::string out = dir.file("stdout"), err = dir.file("stderr");
    const std::string cmd = "cd '" + dir.path().string() + "' && '" + vsl_binary() + "' " + args +
                            " >'" + out + "' 2>'" + err + "' </dev/null";
    const int status = std::system(cmd.c_str());
    Run r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

/// Runs a built-in study, `vsl study ARGS --db study.db --json study.json` in `dir`, requires
/// that it exits 0 (its output's tail in the message otherwise) and returns its view.
inline json run_study(const TempDir& dir, const std::string& args) {
    const Run r = run_vsl(dir, "study " + args + " --db study.db --json study.json");
    INFO(r.out << r.err.substr(r.err.size() > 4000 ? r.err.size() - 4000 : 0));
    REQUIRE(r.code == 0);
    json view;
    std::ifstream(dir.file("study.json")) >> view;
    return view;
}

/// A drained test of about 0.7 s on one core (300 spheres to 2 % axial strain).
inline json small_spec() {
    return json::parse(R"({"kind":"drained","sample":{"generate":{"spheres":300,"seed":1,
        "target_porosity":0.38,"p0_kPa":300,"numerics":{"inertial_number":0.01,
        "density_scale":100}}},"axial_strain_max":0.02,
        "numerics":{"inertial_number":0.005,"records":60}})");
}

/// A drained test checkpointing every 0.05 s; with the defaults it is the demo's test (about
/// 3 s on one core). A test that must catch it running loads it slower (inertial_number).
inline json checkpointed_spec(double axial_strain_max = 0.05, int spheres = 500,
                              double inertial_number = 0.005) {
    json j = json::parse(R"({"kind":"drained","sample":{"generate":{"seed":1,
        "target_porosity":0.38,"p0_kPa":300,"numerics":{"inertial_number":0.01,
        "density_scale":100}}},"numerics":{"records":60,"checkpoint_every_s":0.05}})");
    j["axial_strain_max"] = axial_strain_max;
    j["sample"]["generate"]["spheres"] = spheres;
    j["numerics"]["inertial_number"] = inertial_number;
    return j;
}

/// Logs every write of a job's progress (job, attempt, progress, stage) in the table
/// progress_log of the database, from whichever process writes it.
inline void log_progress_writes(vsl::db::Store& store) {
    store.connection().exec(
        "CREATE TABLE IF NOT EXISTS progress_log (job INTEGER, attempt INTEGER, progress REAL, "
        "stage TEXT, at_ms INTEGER);"
        "CREATE TRIGGER IF NOT EXISTS log_progress AFTER UPDATE OF progress ON jobs BEGIN "
        "INSERT INTO progress_log VALUES (NEW.id, NEW.attempts, NEW.progress, NEW.stage, "
        "CAST((julianday('now') - 2440587.5) * 86400000 AS INTEGER)); END;");
}

/// The smallest progress a job wrote during one attempt (-1 when it wrote none).
inline double least_progress(vsl::db::Store& store, std::int64_t job, std::int64_t attempt) {
    auto st = store.connection().prepare(
        "SELECT coalesce(min(progress), -1) FROM progress_log WHERE job = ?1 AND attempt = ?2");
    st.bind_all(job, attempt);
    st.step();
    return st.column_double(0);
}

/// Every progress write of a job, a line each (attempt, progress, stage, ms), for a failure's
/// message.
inline std::string progress_history(vsl::db::Store& store, std::int64_t job) {
    auto st = store.connection().prepare(
        "SELECT attempt, progress, stage, at_ms FROM progress_log WHERE job = ?1 ORDER BY rowid");
    st.bind_all(job);
    std::string out;
    while (st.step())
        out += std::to_string(st.column_int64(0)) + " " + std::to_string(st.column_double(1)) +
               " " + st.column_text(2) + " " + std::to_string(st.column_int64(3)) + "\n";
    return out;
}

/// Polls `pred` every `every` until it holds or `timeout` passes; returns its last value.
inline bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                       std::chrono::milliseconds every = std::chrono::milliseconds(20)) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (true) {
        if (pred()) return true;
        if (std::chrono::steady_clock::now() >= end) return false;
        std::this_thread::sleep_for(every);
    }
}

struct Reply {
    int status = 0;
    std::string text;
    std::string content_type;
    json body; ///< parsed when the answer is JSON
};

/// A JSON client of one server.
class Client {
  public:
    Client(const std::string& host, int port) : cli_(host, port) {
        cli_.set_read_timeout(std::chrono::seconds(30));
        cli_.set_connection_timeout(std::chrono::seconds(5));
    }
    Reply get(const std::string& path) { return reply(cli_.Get(path.c_str()), path); }
    Reply post(const std::string& path, const std::string& body,
               const std::string& type = "application/json") {
        return reply(cli_.Post(path.c_str(), body, type.c_str()), path);
    }
    Reply del(const std::string& path) { return reply(cli_.Delete(path.c_str()), path); }
    httplib::Client& raw() { return cli_; }

    /// GET /api/jobs/{id}
    json job(std::int64_t id) { return get("/api/jobs/" + std::to_string(id)).body; }
    /// POSTs a spec; REQUIREs 201; returns the id.
    std::int64_t submit(const json& spec) {
        const Reply r = post("/api/jobs", spec.dump());
        INFO(r.text);
        REQUIRE(r.status == 201);
        return r.body.at("id").get<std::int64_t>();
    }
    /// Waits until the job is done, failed or cancelled; returns it.
    json wait_finished(std::int64_t id, std::chrono::milliseconds timeout) {
        json j;
        wait_until(
            [&] {
                j = job(id);
                const std::string s = j.value("state", "");
                return s == "done" || s == "failed" || s == "cancelled";
            },
            timeout, std::chrono::milliseconds(50));
        return j;
    }

  private:
    Reply reply(const httplib::Result& res, const std::string& path) {
        if (!res) FAIL("request " << path << " failed: " << httplib::to_string(res.error()));
        Reply r;
        r.status = res->status;
        r.text = res->body;
        r.content_type = res->get_header_value("Content-Type");
        if (r.content_type.find("json") != std::string::npos) r.body = json::parse(r.text);
        return r;
    }
    httplib::Client cli_;
};

/// When the job's checkpoint was last stored (ms since the epoch; -1 before the first).
inline std::int64_t checkpoint_ms(vsl::db::Store& store, std::int64_t job) {
    auto st = store.connection().prepare(
        "SELECT coalesce(max(updated_ms), -1) FROM checkpoints WHERE job_id = ?1");
    st.bind_all(job);
    st.step();
    return st.column_int64(0);
}

/// Waits until the job runs at `progress` or beyond and then until a checkpoint is stored after
/// that was seen; returns the job as it stands then (its progress is where a kill lands). A
/// job's loop writes progress before it serialises the next checkpoint, so that checkpoint is at
/// least as far on. Waiting for "has a checkpoint" alone is not enough: the progress jumps from
/// generation's end (0.27) to the test's start (0.405) in one write, and a kill between that
/// write and the next checkpoint resumes from the generation's last one.
inline json wait_checkpointed(Client& c, vsl::db::Store& store, std::int64_t id, double progress) {
    json job;
    const bool reached = wait_until(
        [&] {
            job = c.job(id);
            return job["state"] == "running" && job["progress"].get<double>() >= progress;
        },
        std::chrono::seconds(60), std::chrono::milliseconds(10));
    INFO("the job when the wait ended: " << job.dump());
    REQUIRE(reached);
    const std::int64_t seen = checkpoint_ms(store, id);
    REQUIRE(wait_until([&] { return checkpoint_ms(store, id) > seen; }, std::chrono::seconds(30),
                       std::chrono::milliseconds(5)));
    job = c.job(id);
    REQUIRE(job["state"] == "running");
    return job;
}

/// The one error shape: {"error": {"code", "message", "problems": [{field, message}]}} and
/// nothing else.
inline void check_error_shape(const json& body, const std::string& code) {
    INFO(body.dump());
    REQUIRE(body.is_object());
    REQUIRE(body.size() == 1);
    REQUIRE(body.contains("error"));
    const json& e = body["error"];
    REQUIRE(e.at("code").is_string());
    CHECK(e["code"] == code);
    REQUIRE(e.at("message").is_string());
    CHECK_FALSE(e["message"].get<std::string>().empty());
    REQUIRE(e.at("problems").is_array());
    for (const json& p : e["problems"]) {
        REQUIRE(p.at("field").is_string());
        REQUIRE(p.at("message").is_string());
    }
}

/// Loose 400-sphere samples (about 1 s to generate, a few seconds per cyclic test on one core)
/// under a liquefaction curve of 3 amplitudes x 2 seeds. At 300 spheres a loose sample's cell
/// can come out narrower than a test accepts (1.304 mm against 2 x (2 r_max + skin) = 1.314 mm).
inline json small_liquefaction_curve() {
    return json::parse(R"({"kind":"liquefaction_curve","name":"small loose",
        "sample":{"generate":{"spheres":400,"target_porosity":0.46,"adhesion_kPa":3000,
                  "p0_kPa":300,"numerics":{"inertial_number":0.01,"density_scale":100}}},
        "test":{"numerics":{"inertial_number":0.005,"records":100}},
        "amplitudes":[0.08,0.12,0.16],"seeds":[1,2],"max_cycles":30})");
}

/// Polls GET /api/campaigns/{id} until the campaign has ended (or `timeout`); returns it.
inline json wait_campaign(Client& c, std::int64_t id, std::chrono::milliseconds timeout) {
    json view;
    wait_until(
        [&] {
            view = c.get("/api/campaigns/" + std::to_string(id)).body;
            const std::string s = view.value("state", "");
            return s != "queued" && s != "running" && s != "cancelling";
        },
        timeout, std::chrono::milliseconds(200));
    return view;
}

/// Summary and every series of two jobs equal, bit for bit.
inline bool same_result_bits(vsl::db::Store& store, std::int64_t a, std::int64_t b) {
    if (!store.get_summary(a) || store.get_summary(a) != store.get_summary(b)) return false;
    const auto ia = store.series_info(a), ib = store.series_info(b);
    if (ia.size() != ib.size() || ia.empty()) return false;
    for (std::size_t s = 0; s < ia.size(); ++s) {
        const auto da = store.read_series(a, ia[s].name), db = store.read_series(b, ib[s].name);
        if (!da || !db || da->columns != db->columns) return false;
        for (std::size_t c = 0; c < da->data.size(); ++c)
            if (da->data[c].size() != db->data[c].size() ||
                std::memcmp(da->data[c].data(), db->data[c].data(),
                            da->data[c].size() * sizeof(double)) != 0)
                return false;
    }
    return true;
}

/// API + HTTP server on 127.0.0.1 (any free port) + `workers` worker processes, on a database
/// in a temporary folder.
/// The API served on a free loopback port, started.
inline std::unique_ptr<HttpServer> serve_on_loopback(Api& api, ServerOptions server = {}) {
    server.host = "127.0.0.1";
    server.port = 0;
    server.access_log = false;
    auto http = std::make_unique<HttpServer>(api, server);
    http->start();
    return http;
}

class LiveService {
  public:
    explicit LiveService(int workers, ServerOptions server = {}, std::string db = {})
        : db_path_(db.empty() ? dir_.file("vsl.db") : db) {
        { db::Store create(db_path_); }
        SupervisorOptions so;
        so.db_path = db_path_;
        so.workers = workers;
        so.executable = vsl_binary();
        so.restart_backoff = std::chrono::milliseconds(20);
        // progress written often enough to be seen mid-job on a fast machine
        so.extra_args = {"--progress-ms", "50"};
        supervisor_ = std::make_unique<Supervisor>(so);
        ApiOptions ao;
        ao.db_path = db_path_;
        ao.workers_status = [s = supervisor_.get()] { return s->status(); };
        api_ = std::make_unique<Api>(ao);
        http_ = serve_on_loopback(*api_, server);
        supervisor_->start();
        driver_ = std::make_unique<CampaignDriver>(
            CampaignDriverOptions{.db_path = db_path_, .poll = std::chrono::milliseconds(100)});
        driver_->start();
    }
    ~LiveService() {
        http_->stop();
        driver_->stop();
        supervisor_->stop();
    }
    int port() const { return http_->port(); }
    Client client() const { return Client("127.0.0.1", port()); }
    const std::string& db_path() const { return db_path_; }
    /// The test's own connection to the service's database.
    vsl::db::Store store() const { return vsl::db::Store(db_path_); }
    Supervisor& supervisor() { return *supervisor_; }

  private:
    TempDir dir_;
    std::string db_path_;
    std::unique_ptr<Supervisor> supervisor_;
    std::unique_ptr<CampaignDriver> driver_;
    std::unique_ptr<Api> api_;
    std::unique_ptr<HttpServer> http_;
};

} // namespace vsl::service::test
