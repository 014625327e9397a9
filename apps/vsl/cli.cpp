#include "service/cli.hpp"

#include "jobs/accuracy_study.hpp"
#include "jobs/pacer.hpp"
#include "jobs/stability_study.hpp"
#include "service/api.hpp"
#include "service/auth.hpp"
#include "service/campaigns.hpp"
#include "service/execution.hpp"
#include "service/http_server.hpp"
#include "service/reference_csv.hpp"
#include "service/regress.hpp"
#include "service/slurm_executor.hpp"
#include "service/submit.hpp"
#include "service/supervisor.hpp"
#include "service/svg_plot.hpp"
#include "service/task.hpp"
#include "service/text_plot.hpp"
#include "service/worker.hpp"

#include <httplib.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace vsl::service {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kUsage = R"(vsl — virtual soil laboratory

usage:
  vsl run SPEC.json [--db PATH]        run one job here (progress on stderr), store it, print its id
  vsl show ID [--db PATH] [--csv SERIES [--columns a,b]]
                                       a job's state and summary, or one series as CSV
  vsl validate SPEC.json               check a spec: every problem, or the canonical spec
  vsl campaign CAMPAIGN.json [--db PATH] [--workers K] [--json FILE] [--svg FILE]
                                       queue a campaign (liquefaction curve, sweep, accuracy
                                       study), run it here on K workers, print its table and
                                       regression; `vsl campaign show ID` prints a stored one
  vsl study stability [--full] [--json FILE]
                                       stiff/extreme cases: each runs with a closed energy
                                       balance or stops with a named cause (reduced by default)
  vsl study accuracy [--full] [--db PATH] [--workers K] [--json FILE] [--svg FILE]
                                       error against wall time of cheaper settings, against
                                       the seed scatter (reduced by default; stored as a
                                       campaign, served by `vsl serve`)
  vsl regress SUITE_DIR [--update] [--only NAME,...] [--threads N] [--report FILE]
                                       run a suite of reference scenes and compare them with
                                       their baselines: a table of every drift, exit 1 on drift,
                                       2 on a suite error; --update records the baselines
  vsl serve [--db PATH] [--host 127.0.0.1] [--port 8080] [--workers K] [--web DIR]
            [--progress-ms 1000]
            [--executor local|slurm] [--slurm-dir DIR] [--slurm-partition P]
            [--slurm-account A] [--slurm-time T] [--slurm-cpus N] [--slurm-sbatch "OPTS"]
            [--slurm-vsl PATH]
                                       the batch service: REST API + K worker processes, and
                                       with --executor slurm (or any --slurm-*) jobs run as
                                       tasks of Slurm job arrays; a worker writes a running
                                       job's progress every --progress-ms
  vsl demo [--db PATH] [--port 8080] [--workers K] [--no-serve]
                                       serve, submit a small drained test through the API,
                                       print its q-eps1 curve, keep serving (Ctrl-C stops)
  vsl worker --db PATH                 (internal) one worker process of `vsl serve`
  vsl task DIR                         (internal) one Slurm task: the job of a job folder

The database is one SQLite file, ./vsl.db unless --db says otherwise.
)";

/// --key value / --key=value options and positional arguments.
struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> options;
    std::set<std::string> flags;

    std::string get(const std::string& key, const std::string& def) const {
        auto it = options.find(key);
        return it == options.end() ? def : it->second;
    }
    bool has(const std::string& key) const { return options.count(key) || flags.count(key); }
};

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

Args parse_args(int argc, char** argv, int first, const std::set<std::string>& valued,
                const std::set<std::string>& flag_names) {
    Args a;
    for (int i = first; i < argc; ++i) {
        std::string s = argv[i];
        if (s.rfind("--", 0) != 0 || s == "--") {
            a.positional.push_back(s);
            continue;
        }
        std::string key = s.substr(2), value;
        const auto eq = key.find('=');
        const bool inline_value = eq != std::string::npos;
        if (inline_value) {
            value = key.substr(eq + 1);
            key = key.substr(0, eq);
        }
        if (flag_names.count(key)) {
            if (inline_value) throw UsageError("--" + key + " takes no value");
            a.flags.insert(key);
        } else if (valued.count(key)) {
            if (!inline_value) {
                if (i + 1 >= argc) throw UsageError("--" + key + " needs a value");
                value = argv[++i];
            }
            a.options[key] = value;
        } else {
            throw UsageError("unknown option --" + key);
        }
    }
    return a;
}

int int_option(const Args& a, const std::string& key, int def, int lo, int hi) {
    if (!a.options.count(key)) return def;
    const std::string& v = a.options.at(key);
    try {
        std::size_t used = 0;
        const int i = std::stoi(v, &used);
        if (used != v.size() || i < lo || i > hi) throw std::out_of_range(v);
        return i;
    } catch (const std::exception&) {
        throw UsageError("--" + key + " must be an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], not '" + v + "'");
    }
}

/// How often a worker writes a running job's progress to the store (--progress-ms): each write
/// is a transaction that other writers wait for, so more than one per 10 ms only costs.
int progress_ms(const Args& a) {
    return int_option(a, "progress-ms", 1000, 10, 3600000);
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UsageError("cannot read " + path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void print_problems(const std::string& what, const std::vector<Problem>& problems) {
    std::fprintf(stderr, "vsl: %s has %zu problem%s:\n", what.c_str(), problems.size(),
                 problems.size() == 1 ? "" : "s");
    for (const auto& p : problems)
        std::fprintf(stderr, "  %s: %s\n", p.field.empty() ? "(spec)" : p.field.c_str(),
                     p.message.c_str());
}

/// Parses a spec file; prints and returns nullopt on invalid JSON.
std::optional<json> read_spec_file(const std::string& path) {
    const std::string text = read_file(path);
    try {
        return json::parse(text);
    } catch (const json::parse_error& e) {
        print_problems(path, {{"", std::string("not JSON: ") + e.what()}});
        return std::nullopt;
    }
}

std::string iso_time(std::int64_t ms) {
    const std::time_t t = static_cast<std::time_t>(ms / 1000);
    std::tm tm{};
    ::gmtime_r(&t, &tm);
    char buf[40];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

// ---- signals ------------------------------------------------------------------------------

/// Blocks SIGINT/SIGTERM in every thread made after it and takes them on its own thread, so a
/// Ctrl-C becomes a flag the program checks (and child processes unblock them before exec).
class SignalWaiter {
  public:
    SignalWaiter() {
        sigemptyset(&set_);
        sigaddset(&set_, SIGINT);
        sigaddset(&set_, SIGTERM);
        pthread_sigmask(SIG_BLOCK, &set_, nullptr);
        std::signal(SIGPIPE, SIG_IGN);
        thread_ = std::thread([this] {
            int sig = 0;
            while (sigwait(&set_, &sig) == 0) {
                if (quit_.load()) return;
                std::lock_guard lock(mutex_);
                signalled_ = true;
                cv_.notify_all();
                if (sig == SIGTERM || sig == SIGINT) return;
            }
        });
    }
    ~SignalWaiter() {
        quit_ = true;
        {
            std::lock_guard lock(mutex_);
            if (!signalled_) pthread_kill(thread_.native_handle(), SIGTERM);
        }
        thread_.join();
    }
    bool signalled() {
        std::lock_guard lock(mutex_);
        return signalled_;
    }
    void wait() {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [this] { return signalled_; });
    }
    /// True when signalled within `d`.
    bool wait_for(std::chrono::milliseconds d) {
        std::unique_lock lock(mutex_);
        return cv_.wait_for(lock, d, [this] { return signalled_; });
    }

  private:
    sigset_t set_{};
    std::atomic<bool> quit_{false};
    std::mutex mutex_;
    std::condition_variable cv_;
    bool signalled_ = false;
    std::thread thread_;
};

std::atomic<bool> g_worker_stop{false};
extern "C" void on_worker_signal(int) {
    g_worker_stop = true;
}

// ---- progress on stderr -------------------------------------------------------------------

class ProgressPrinter {
  public:
    explicit ProgressPrinter(std::string label) : label_(std::move(label)), tty_(::isatty(2)) {}
    void update(double fraction, double eta_s, const std::string& stage) {
        if (tty_ && fraction < 1 && !draws_.due()) return;
        const std::string line = label_ + " " + progress_line(fraction, eta_s, stage);
        if (tty_) {
            std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
            dirty_ = true;
        } else if (fraction >= next_) { // a log file: one line per tenth
            std::fprintf(stderr, "%s\n", line.c_str());
            next_ = std::floor(fraction * 10 + 1) / 10;
        }
        std::fflush(stderr);
    }
    void done() {
        if (dirty_) std::fprintf(stderr, "\n");
        dirty_ = false;
    }

  private:
    std::string label_;
    bool tty_;
    bool dirty_ = false;
    double next_ = 0;
    jobs::Pacer draws_{std::chrono::milliseconds(100)};
};

// ---- commands ------------------------------------------------------------------------------

int cmd_validate(const Args& a) {
    if (a.positional.size() != 1) throw UsageError("validate needs one SPEC.json");
    auto spec = read_spec_file(a.positional[0]);
    if (!spec) return 2;
    std::vector<Problem> problems;
    const jobs::JobSpec s = jobs::parse_spec(*spec, problems);
    if (!problems.empty()) {
        print_problems(a.positional[0], problems);
        return 2;
    }
    std::printf("%s\n", jobs::canonical_spec(s).dump(2).c_str());
    return 0;
}

int cmd_run(const Args& a) {
    if (a.positional.size() != 1) throw UsageError("run needs one SPEC.json");
    auto spec = read_spec_file(a.positional[0]);
    if (!spec) return 2;
    const std::string db_path = a.get("db", "vsl.db");
    db::Store store(db_path);
    std::vector<Problem> problems;
    const Submission sub = check_submission(store, *spec, problems);
    if (!problems.empty()) {
        print_problems(a.positional[0], problems);
        return 2;
    }
    const std::string me = worker_name(::getpid());
    std::int64_t id = 0;
    {
        auto tx = store.transaction(); // queued and ours at once: no server worker takes it
        id = queue_job(store, sub);
        claim_job(store, id, me);
        tx.commit();
    }
    const db::JobRow job = *store.get_job(id);
    std::fprintf(stderr, "vsl: job %lld (%s) in %s\n", static_cast<long long>(id), job.kind.c_str(),
                 db_path.c_str());

    static std::atomic<bool> cancel{false};
    struct sigaction sa {};
    sa.sa_handler = [](int) { cancel = true; };
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);

    ProgressPrinter bar("job " + std::to_string(id));
    ExecuteOptions opts;
    opts.cancel = &cancel;
    opts.on_progress = [&](const jobs::Progress& p) { bar.update(p.fraction, p.eta_s, p.stage); };
    const auto t0 = std::chrono::steady_clock::now();
    const ExecuteResult r = execute_job(store, job, opts);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.outcome == Outcome::done) bar.update(1, 0, "done");
    bar.done();
    std::printf("%lld\n", static_cast<long long>(id));
    switch (r.outcome) {
    case Outcome::done:
        std::fprintf(stderr, "vsl: job %lld done in %s; `vsl show %lld` prints its summary\n",
                     static_cast<long long>(id), duration_text(secs).c_str(),
                     static_cast<long long>(id));
        return 0;
    case Outcome::cancelled:
        std::fprintf(stderr, "vsl: job %lld cancelled\n", static_cast<long long>(id));
        return 130;
    default:
        std::fprintf(stderr, "vsl: job %lld %s: %s\n", static_cast<long long>(id),
                     std::string(to_string(r.outcome)).c_str(), r.message.c_str());
        return 1;
    }
}

int cmd_show(const Args& a) {
    if (a.positional.size() != 1) throw UsageError("show needs one job ID");
    std::int64_t id = 0;
    try {
        id = parse_int("ID", a.positional[0]);
    } catch (const ApiError& e) {
        throw UsageError(e.what());
    }
    const std::string db_path = a.get("db", "vsl.db");
    if (!fs::exists(db_path)) {
        std::fprintf(stderr, "vsl: no database %s (give one with --db)\n", db_path.c_str());
        return 1;
    }
    db::Store store(db_path);
    auto job = store.get_job(id);
    if (!job) {
        std::fprintf(stderr, "vsl: no job %lld in %s\n", static_cast<long long>(id),
                     db_path.c_str());
        return 1;
    }
    if (a.options.count("csv")) {
        const std::string name = a.options.at("csv");
        std::vector<std::string> cols;
        if (a.options.count("columns")) cols = split_list(a.options.at("columns"));
        std::optional<db::SeriesData> data;
        try {
            data = store.read_series(id, name, cols);
        } catch (const std::invalid_argument& e) {
            std::fprintf(stderr, "vsl: %s\n", e.what());
            return 2;
        }
        if (!data) {
            std::fprintf(stderr, "vsl: job %lld has no series '%s'\n", static_cast<long long>(id),
                         name.c_str());
            return 1;
        }
        std::fputs(format_csv(data->columns, data->data).c_str(), stdout);
        return 0;
    }
    std::printf("job %lld  %s  %s  %.0f%%%s%s\n", static_cast<long long>(job->id),
                job->kind.c_str(), std::string(db::to_string(job->state)).c_str(),
                job->progress * 100, job->stage.empty() ? "" : "  ", job->stage.c_str());
    std::printf("  created  %s\n", iso_time(job->created_ms).c_str());
    if (job->started_ms) std::printf("  started  %s\n", iso_time(*job->started_ms).c_str());
    if (job->finished_ms && job->started_ms)
        std::printf("  finished %s (%s after the last start)\n",
                    iso_time(*job->finished_ms).c_str(),
                    duration_text((*job->finished_ms - *job->started_ms) / 1000.0).c_str());
    std::printf("  attempts %lld%s%s\n", static_cast<long long>(job->attempts),
                job->worker ? ", worker " : "", job->worker ? job->worker->c_str() : "");
    if (job->eta_s && job->state == db::JobState::running)
        std::printf("  eta      %s\n", duration_text(*job->eta_s).c_str());
    if (job->error) std::printf("  error    %s\n", job->error->c_str());
    if (auto summary = store.get_summary(id))
        std::printf("summary:\n%s\n", json::parse(*summary).dump(2).c_str());
    const auto series = store.series_info(id);
    if (!series.empty()) std::printf("series (export with --csv NAME):\n");
    for (const auto& s : series) {
        std::string cols;
        for (const auto& c : s.columns) cols += (cols.empty() ? "" : ", ") + c;
        std::printf("  %s: %lld rows; %s\n", s.name.c_str(), static_cast<long long>(s.rows),
                    cols.c_str());
    }
    const auto samples = store.samples_of_job(id);
    for (auto sid : samples) std::printf("sample %lld\n", static_cast<long long>(sid));
    return 0;
}

int cmd_worker(const Args& a) {
    WorkerOptions o;
    o.db_path = a.get("db", "vsl.db");
    o.name = a.get("name", "");
    o.exit_when_idle = a.has("exit-when-idle");
    o.parent = int_option(a, "parent", 0, 0, INT32_MAX);
    o.execute.progress_interval = std::chrono::milliseconds(progress_ms(a));
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e [worker " + std::to_string(::getpid()) + "] %l: %v");
    struct sigaction sa {};
    sa.sa_handler = on_worker_signal;
    sigaction(SIGTERM, &sa, nullptr);
    std::signal(SIGINT, SIG_IGN); // Ctrl-C reaches the server, which stops its workers
    run_worker(o, g_worker_stop);
    return 0;
}

/// `vsl task DIR`: exit 0 with a result, 1 when the job failed (failure.json says why), 75
/// (EX_TEMPFAIL) when stopped by a signal without a verdict: the next task resumes.
int cmd_task(const Args& a) {
    if (a.positional.size() != 1) throw UsageError("task needs one job folder");
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e [task " + std::to_string(::getpid()) + "] %l: %v");
    struct sigaction sa {};
    sa.sa_handler = on_worker_signal;
    // scancel and pre-emption send SIGTERM; a --signal option of sbatch may send SIGUSR1
    for (int sig : {SIGTERM, SIGINT, SIGUSR1}) sigaction(sig, &sa, nullptr);
    TaskOptions o;
    o.stop = &g_worker_stop;
    spdlog::info("task: job folder {} on {}", a.positional[0], worker_name(::getpid()));
    const TaskResult r = run_task(a.positional[0], o);
    switch (r.outcome) {
    case TaskOutcome::done:
        spdlog::info("task: done");
        return 0;
    case TaskOutcome::failed:
        spdlog::error("task: the job failed: {}", r.message);
        return 1;
    case TaskOutcome::stopped:
        spdlog::info("task: stopped by a signal; the next task resumes from the checkpoint");
        return 75;
    }
    return 1;
}

/// The Slurm executor's options from `serve`'s arguments; std::nullopt when none asks for it.
std::optional<SlurmExecutorOptions> slurm_options(const Args& a, const std::string& db_path) {
    bool wanted = a.get("executor", "local") == "slurm";
    for (const auto& [key, value] : a.options) wanted = wanted || key.rfind("slurm-", 0) == 0;
    if (!wanted) return std::nullopt;
    SlurmExecutorOptions o;
    o.db_path = db_path;
    const fs::path db_dir = fs::absolute(db_path).parent_path();
    o.root = a.get("slurm-dir", (db_dir / "slurm").string());
    o.slurm.partition = a.get("slurm-partition", "");
    o.slurm.account = a.get("slurm-account", "");
    o.slurm.time_limit = a.get("slurm-time", "");
    o.slurm.cpus_per_task = int_option(a, "slurm-cpus", 1, 1, 4096);
    std::istringstream extra(a.get("slurm-sbatch", ""));
    for (std::string opt; extra >> opt;) o.slurm.extra_args.push_back(opt);
    o.vsl_binary = a.get("slurm-vsl", "");
    return o;
}

/// The web/ folder to serve: --web, else ./web, else web/ beside or above the binary.
std::string find_web_dir(const Args& a) {
    if (a.options.count("web")) return a.options.at("web");
    std::vector<fs::path> candidates = {fs::current_path() / "web"};
    try {
        const fs::path exe = fs::path(self_executable()).parent_path();
        candidates.push_back(exe / "web");
        candidates.push_back(exe.parent_path() / "web");
    } catch (const std::exception&) {
    }
    for (const auto& c : candidates)
        if (fs::is_regular_file(c / "index.html")) return c.string();
    return {};
}

/// The running service of `serve` and `demo`.
struct Service {
    std::string db_path;
    std::string host;
    std::optional<std::string> token;
    std::unique_ptr<Supervisor> supervisor;
    std::unique_ptr<SlurmExecutor> slurm;
    std::unique_ptr<Api> api;
    std::unique_ptr<HttpServer> http;
    int port = 0;

    explicit Service(const Args& a, int default_port) {
        db_path = a.get("db", "vsl.db");
        if (db_path == ":memory:" || db_path.empty())
            throw UsageError("the service needs a database file that its workers share");
        host = a.get("host", "127.0.0.1");
        const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        const int workers = int_option(a, "workers", cores, 0, 256);
        const int port_wanted = int_option(a, "port", default_port, 0, 65535);
        { db::Store migrate(db_path); } // create / migrate once, up front
        const std::string token_file = token_path(db_path);
        const std::string t = load_or_create_token(token_file);
        if (!is_loopback_host(host)) token = t;

        ApiOptions ao;
        ao.db_path = db_path;
        ao.token = token;
        supervisor = std::make_unique<Supervisor>(
            SupervisorOptions{.db_path = db_path,
                              .workers = workers,
                              .extra_args = {"--progress-ms", std::to_string(progress_ms(a))}});
        ao.workers_status = [s = supervisor.get()] { return s->status(); };
        const std::string executor = a.get("executor", "local");
        if (executor != "local" && executor != "slurm")
            throw UsageError("--executor must be local or slurm, not '" + executor + "'");
        if (auto so = slurm_options(a, db_path)) {
            slurm = std::make_unique<SlurmExecutor>(std::move(*so));
            ao.executors.push_back("slurm");
            ao.slurm_status = [s = slurm.get()] { return s->status(); };
        }
        ao.default_executor = executor;
        api = std::make_unique<Api>(ao);
        ServerOptions so;
        so.host = host;
        so.port = port_wanted;
        so.web_dir = find_web_dir(a);
        http = std::make_unique<HttpServer>(*api, so);
        port = http->bind(); // fails before any worker starts when the port is taken
        supervisor->start(); // requeues the jobs of workers that are gone, then starts K
        if (slurm) slurm->start();
        http->start();
        if (a.options.count("port-file")) std::ofstream(a.options.at("port-file")) << port << "\n";
        spdlog::info("serving http://{}:{} (database {}, {} worker{}{}{}{})", host, port, db_path,
                     workers, workers == 1 ? "" : "s", slurm ? ", Slurm executor" : "",
                     so.web_dir.empty() ? "" : ", web page from ", so.web_dir);
        if (token)
            spdlog::info("bound beyond loopback: write requests need 'Authorization: Bearer "
                         "<token>' with the token in {}",
                         token_file);
    }

    void stop() {
        http->stop();
        if (slurm) slurm->stop(); // its tasks run on; the next start follows them again
        supervisor->stop();
        spdlog::info("stopped");
    }

    std::string client_host() const {
        return host == "0.0.0.0" ? "127.0.0.1" : host == "::" ? "::1" : host;
    }
};

int cmd_serve(const Args& a) {
    SignalWaiter signals;
    Service service(a, 8080);
    signals.wait();
    service.stop();
    return 0;
}

/// Pulls a JSON answer; throws with the API's message on an error status.
json api_get(httplib::Client& cli, const std::string& path) {
    auto res = cli.Get(path.c_str());
    if (!res) throw std::runtime_error("GET " + path + ": " + httplib::to_string(res.error()));
    json j = json::parse(res->body);
    if (res->status >= 400)
        throw std::runtime_error("GET " + path + ": " + j["error"]["message"].get<std::string>());
    return j;
}

int cmd_demo(const Args& a) {
    SignalWaiter signals;
    Service service(a, 8080);
    // the demo's own polling would bury its progress bar in the access log: quiet until done
    auto access = spdlog::get("access");
    if (access) access->set_level(spdlog::level::off);
    httplib::Client cli(service.client_host(), service.port);
    cli.set_read_timeout(std::chrono::seconds(30));
    if (service.token) cli.set_bearer_token_auth(service.token->c_str());
    int rc = 0;
    try {
        auto res = cli.Post("/api/jobs", demo_spec_json(), "application/json");
        if (!res) throw std::runtime_error("POST /api/jobs: " + httplib::to_string(res.error()));
        const json posted = json::parse(res->body);
        if (res->status != 201)
            throw std::runtime_error("POST /api/jobs: " + posted["error"]["message"].dump());
        const std::int64_t id = posted["id"];
        std::fprintf(stderr,
                     "vsl demo: submitted a small drained triaxial test (500 spheres, p0 = 300 "
                     "kPa) as job %lld: POST http://%s:%d/api/jobs\n",
                     static_cast<long long>(id), service.client_host().c_str(), service.port);
        ProgressPrinter bar("job " + std::to_string(id));
        json job;
        while (true) {
            job = api_get(cli, "/api/jobs/" + std::to_string(id));
            const std::string state = job["state"];
            bar.update(job["progress"].get<double>(),
                       job["eta_s"].is_null() ? -1.0 : job["eta_s"].get<double>(),
                       state == "running" ? job["stage"].get<std::string>() : state);
            if (state != "queued" && state != "running") break;
            if (signals.wait_for(std::chrono::milliseconds(500))) break;
        }
        bar.done();
        if (signals.signalled()) {
            service.stop();
            return 130;
        }
        if (job["state"] != "done") {
            std::fprintf(stderr, "vsl demo: job %lld %s: %s\n", static_cast<long long>(id),
                         job["state"].get<std::string>().c_str(),
                         job["error"].is_null() ? "" : job["error"].get<std::string>().c_str());
            rc = 1;
        } else {
            const std::string url =
                "/api/jobs/" + std::to_string(id) + "/series?name=main&x=eps1&y=q_kPa";
            const json s = api_get(cli, url);
            std::vector<double> eps = s["data"][0], q = s["data"][1];
            for (double& e : eps) e *= 100; // percent reads better
            std::printf("\nq-eps1 curve of job %lld (GET %s):\n\n", static_cast<long long>(id),
                        url.c_str());
            std::printf("%s\n", plot_curve(eps, q, "eps1 [%]", "q [kPa]").c_str());
            std::printf("  %10s  %10s\n", "eps1 [%]", "q [kPa]");
            const std::size_t step = std::max<std::size_t>(1, eps.size() / 12);
            for (std::size_t i = 0; i < eps.size(); i += step)
                std::printf("  %10.3f  %10.2f\n", eps[i], q[i]);
            if (eps.size() > 1 && (eps.size() - 1) % step != 0)
                std::printf("  %10.3f  %10.2f\n", eps.back(), q.back());
            std::fflush(stdout);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vsl demo: %s\n", e.what());
        rc = 1;
    }
    if (access) access->set_level(spdlog::level::info);
    if (!a.has("no-serve")) {
        std::fprintf(stderr,
                     "\nvsl demo: still serving at http://%s:%d (API: /api/openapi.json); "
                     "Ctrl-C stops\n",
                     service.client_host().c_str(), service.port);
        signals.wait();
    }
    service.stop();
    return rc;
}

/// Columns padded to their widest cell; strings bare, fractions to 4 digits.
std::string cell_text(const json& v) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_float()) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
        return buf;
    }
    return v.dump();
}

void print_table(const json& table) {
    const auto cell = cell_text;
    const json& columns = table["columns"];
    std::vector<std::size_t> width;
    for (const json& c : columns) width.push_back(cell(c).size());
    for (const json& row : table["rows"])
        for (std::size_t i = 0; i < row.size() && i < width.size(); ++i)
            width[i] = std::max(width[i], std::min<std::size_t>(cell(row[i]).size(), 60));
    auto print_row = [&](const json& row) {
        for (std::size_t i = 0; i < row.size() && i < width.size(); ++i)
            std::printf("%s%-*s", i ? "  " : "", int(width[i]), cell(row[i]).substr(0, 60).c_str());
        std::printf("\n");
    };
    print_row(columns);
    for (const json& row : table["rows"]) print_row(row);
}

/// Queues a checked campaign in the database and runs it on K local workers until it ends
/// (Ctrl-C cancels it); returns its final view.
json run_campaign_here(const std::string& db_path, const jobs::CampaignPlan& plan, int workers,
                       SignalWaiter& signals) {
    db::Store store(db_path);
    const QueuedCampaign q = queue_campaign(store, plan);
    std::fprintf(stderr, "vsl: campaign %lld (%s, %zu jobs) in %s on %d worker%s\n",
                 static_cast<long long>(q.id), jobs::to_string(plan.kind).c_str(), q.jobs.size(),
                 db_path.c_str(), workers, workers == 1 ? "" : "s");
    Supervisor supervisor(SupervisorOptions{.db_path = db_path, .workers = workers});
    supervisor.start();
    ProgressPrinter bar("campaign " + std::to_string(q.id));
    while (true) {
        const json view = campaign_view(store, *store.get_campaign(q.id), false);
        const std::string state = view["state"];
        const auto& c = view["counts"];
        bar.update(view["progress"].get<double>(), -1,
                   state + ": " + c["done"].dump() + " done, " + c["running"].dump() +
                       " running, " + c["queued"].dump() + " queued, " + c["failed"].dump() +
                       " failed");
        if (state != "queued" && state != "running" && state != "cancelling") break;
        if (signals.wait_for(std::chrono::milliseconds(500)) &&
            store.get_campaign(q.id)->state != "cancelled") {
            cancel_campaign(store, q.id);
            std::fprintf(stderr, "\nvsl: cancelling campaign %lld\n", static_cast<long long>(q.id));
        }
    }
    bar.done();
    supervisor.stop();
    return campaign_view(store, *store.get_campaign(q.id), true);
}

int cores() {
    return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + path);
}

/// The error-against-wall-time charts of an accuracy study's view, one per test.
std::vector<SvgChart> accuracy_charts(const json& view) {
    const json& plot = view["accuracy"]["plot"];
    std::vector<SvgChart> charts;
    for (const json& s : plot["series"]) {
        const std::string test = s["test"];
        if (charts.empty() || charts.back().title != test)
            charts.push_back({test, plot["x"], plot["y"], true, true, {}});
        SvgSeries series{s["label"], {}, 0};
        if (s.contains("points"))
            for (const json& p : s["points"])
                series.points.emplace_back(p[0].get<double>(), p[1].get<double>());
        else if (s["level"].is_number())
            series.level = s["level"].get<double>();
        charts.back().series.push_back(std::move(series));
    }
    return charts;
}

/// The liquefaction curve of a campaign: q_cyc/(2 p0) against N_liq on a log axis, a scatter
/// per seed and the regression line over the liquefied runs (Fig. 15).
std::vector<SvgChart> liquefaction_charts(const json& view) {
    const json& liq = view["liquefaction"];
    SvgChart chart{view.value("name", std::string("liquefaction curve")),
                   "N_liq (cycles)",
                   "q_cyc/(2 p0)",
                   true,
                   false,
                   {}};
    std::map<std::int64_t, SvgSeries> by_seed;
    double n_min = INFINITY, n_max = 0;
    for (const json& r : liq["runs"]) {
        if (!r.value("liquefied", false) || !r["N_liq"].is_number()) continue;
        const double n = r["N_liq"], amplitude = r["amplitude"];
        const std::int64_t seed = r.value("seed", std::int64_t{0});
        SvgSeries& s = by_seed[seed];
        s.label = "seed " + std::to_string(seed);
        s.joined = false;
        s.points.emplace_back(n, amplitude);
        n_min = std::min(n_min, n);
        n_max = std::max(n_max, n);
    }
    for (auto& [seed, s] : by_seed) chart.series.push_back(std::move(s));
    const json& reg = liq["regression"];
    if (reg.is_object() && n_max > n_min) {
        const double a = reg["intercept"], b = reg["slope"];
        char label[64];
        std::snprintf(label, sizeof label, "regression, slope %.4f", b);
        chart.series.push_back(
            {label,
             {{n_min, a + b * std::log10(n_min)}, {n_max, a + b * std::log10(n_max)}},
             0,
             true});
    }
    return {chart};
}

/// Each test's reference, seed scatter and the cheapest settings below it.
void print_accuracy(const json& view) {
    for (const json& t : view["accuracy"]["tests"]) {
        std::printf("\n%s: reference %s s; seed scatter:", t["label"].get<std::string>().c_str(),
                    t.value("reference_wall_s", json()).dump().c_str());
        const json scatter = t.value("scatter", json::object());
        for (auto it = scatter.begin(); it != scatter.end(); ++it)
            std::printf(" %s %s", it.key().c_str(), cell_text(it.value()).c_str());
        std::printf("\n  cheapest below the scatter: %s\n",
                    t.value("recommended", json::object()).dump().c_str());
    }
}

/// `vsl campaign FILE`: a campaign run here; its table, and a liquefaction curve's regression.
int cmd_campaign(const Args& a) {
    const bool show = a.positional.size() == 2 && a.positional[0] == "show";
    if (a.positional.size() != 1 && !show)
        throw UsageError("campaign needs one CAMPAIGN.json, or: show ID");
    const std::string db_path = a.get("db", "vsl.db");
    json view;
    if (show) {
        db::Store store(db_path);
        const auto row = store.get_campaign(std::stoll(a.positional[1]));
        if (!row) throw std::runtime_error("no campaign " + a.positional[1] + " in " + db_path);
        view = campaign_view(store, *row, true);
    } else {
        auto spec = read_spec_file(a.positional[0]);
        if (!spec) return 2;
        const int workers = int_option(a, "workers", cores(), 1, 256);
        jobs::CampaignPlan plan;
        {
            db::Store store(db_path);
            std::vector<Problem> problems;
            plan = check_campaign(store, *spec, problems);
            if (plan.executor != "local")
                problems.push_back({"executor", "`vsl campaign` runs its jobs here (local); queue "
                                                "a Slurm campaign on `vsl serve --executor slurm` "
                                                "with POST /api/campaigns"});
            if (!problems.empty()) {
                print_problems(a.positional[0], problems);
                return 2;
            }
        }
        SignalWaiter signals;
        view = run_campaign_here(db_path, plan, workers, signals);
    }
    print_table(view["table"]);
    if (view.contains("accuracy")) print_accuracy(view);
    if (a.options.count("svg")) {
        if (view.contains("accuracy"))
            write_text(a.options.at("svg"), render_svg(accuracy_charts(view)));
        else if (view.contains("liquefaction"))
            write_text(a.options.at("svg"), render_svg(liquefaction_charts(view)));
        else
            std::fprintf(stderr,
                         "vsl: --svg: a %s campaign has no chart (liquefaction curves and "
                         "accuracy studies have one); none written\n",
                         view.value("kind", std::string("?")).c_str());
    }
    if (view.contains("liquefaction")) {
        const json& reg = view["liquefaction"]["regression"];
        if (reg.is_object())
            std::printf("\nq_cyc/(2 p0) = %.4f %+.4f log10 N  (r2 %.3f, %s liquefied runs; "
                        "paper: slope -0.0365 model, -0.0299 experiments)\n",
                        reg["intercept"].get<double>(), reg["slope"].get<double>(),
                        reg["r2"].get<double>(), reg["points"].dump().c_str());
        else
            std::printf("\nno regression: %s\n",
                        view["liquefaction"]["regression_note"].get<std::string>().c_str());
    }
    if (a.options.count("json")) write_text(a.options.at("json"), view.dump(1) + "\n");
    std::fprintf(stderr, "vsl: campaign %lld %s\n",
                 static_cast<long long>(view["id"].get<std::int64_t>()),
                 view["state"].get<std::string>().c_str());
    return view["state"] == "done" ? 0 : 1;
}

/// `vsl study accuracy`: the error of cheaper settings against the costliest, and the seed
/// scatter it is read against; stored as a campaign in --db, like any other.
int cmd_study_accuracy(const Args& a) {
    const std::string db_path = a.get("db", "vsl.db");
    const int workers = int_option(a, "workers", cores(), 1, 256);
    const json spec = jobs::accuracy_study_spec(!a.has("full"));
    jobs::CampaignPlan plan;
    {
        db::Store store(db_path);
        std::vector<Problem> problems;
        plan = check_campaign(store, spec, problems);
        if (!problems.empty()) {
            print_problems("the built-in accuracy study", problems);
            return 1;
        }
    }
    SignalWaiter signals;
    const json view = run_campaign_here(db_path, plan, workers, signals);
    print_table(view["table"]);
    print_accuracy(view);
    if (a.options.count("json")) write_text(a.options.at("json"), view.dump(1) + "\n");
    if (a.options.count("svg")) write_text(a.options.at("svg"), render_svg(accuracy_charts(view)));
    std::fprintf(stderr, "vsl: accuracy study stored as campaign %lld in %s (%s)\n",
                 static_cast<long long>(view["id"].get<std::int64_t>()), db_path.c_str(),
                 view["state"].get<std::string>().c_str());
    return view["state"] == "done" ? 0 : 1;
}

/// `vsl study stability [--full] [--json FILE]`: the stiff and extreme cases, one line each.
int cmd_study(const Args& a) {
    if (a.positional.size() == 1 && a.positional[0] == "accuracy") return cmd_study_accuracy(a);
    if (a.positional.size() != 1 || a.positional[0] != "stability")
        throw UsageError("study needs a study name: stability or accuracy");
    const bool full = a.has("full");
    json table = json::array();
    int unexpected = 0;
    std::printf("%-15s %-8s %-11s %8s  %s\n", "case", "outcome", "as stated", "wall s",
                "energy error / diagnosis");
    for (const auto& c : jobs::stability_cases(!full)) {
        const jobs::StabilityOutcome o = jobs::run_stability_case(c);
        unexpected += o.as_expected ? 0 : 1;
        std::printf("%-15s %-8s %-11s %8.1f  %s\n", o.name.c_str(), o.stable ? "ran" : "stopped",
                    o.as_expected ? "yes" : "NO", o.wall_s,
                    o.stable ? std::to_string(o.energy_error).c_str() : o.error.c_str());
        std::fflush(stdout);
        json row = jobs::to_json(o);
        row["description"] = c.description;
        table.push_back(row);
    }
    if (a.options.count("json")) {
        std::FILE* f = std::fopen(a.options.at("json").c_str(), "w");
        if (!f) throw std::runtime_error("cannot write " + a.options.at("json"));
        std::fputs(table.dump(1).c_str(), f);
        std::fclose(f);
    }
    return unexpected == 0 ? 0 : 1;
}

/// `vsl regress SUITE_DIR ...`: the suite runs in this process; regress.hpp does the work.
int cmd_regress(const Args& a) {
    if (a.positional.size() != 1) throw UsageError("regress needs one SUITE_DIR");
    regress::RegressOptions o;
    o.suite_dir = a.positional[0];
    o.update = a.has("update");
    if (a.options.count("only")) o.only = split_list(a.options.at("only"));
    o.threads = int_option(a, "threads", 1, 1, 256);
    o.report_file = a.get("report", "");
    return regress::run_regress(o, stdout, stderr);
}

} // namespace

std::string demo_spec_json() {
    return R"({"kind":"drained","name":"demo drained test",)"
           R"("sample":{"generate":{"spheres":500,"seed":1,"target_porosity":0.38,"p0_kPa":300,)"
           R"("numerics":{"inertial_number":0.01,"density_scale":100}}},)"
           R"("axial_strain_max":0.05,"numerics":{"inertial_number":0.005,"records":60}})";
}

int cli_main(int argc, char** argv) {
    // logs go to stderr: stdout carries results (job ids, CSV, the demo's curve)
    spdlog::set_default_logger(spdlog::stderr_color_mt("vsl"));
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %l: %v");
    if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "help" ||
        std::string(argv[1]) == "-h") {
        std::fputs(kUsage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    const std::string cmd = argv[1];
    try {
        if (cmd == "run") return cmd_run(parse_args(argc, argv, 2, {"db"}, {}));
        if (cmd == "show") return cmd_show(parse_args(argc, argv, 2, {"db", "csv", "columns"}, {}));
        if (cmd == "validate") return cmd_validate(parse_args(argc, argv, 2, {}, {}));
        if (cmd == "campaign")
            return cmd_campaign(parse_args(argc, argv, 2, {"db", "workers", "json", "svg"}, {}));
        if (cmd == "study")
            return cmd_study(parse_args(argc, argv, 2, {"json", "svg", "db", "workers"}, {"full"}));
        if (cmd == "regress")
            return cmd_regress(
                parse_args(argc, argv, 2, {"only", "threads", "report"}, {"update"}));
        if (cmd == "serve")
            return cmd_serve(
                parse_args(argc, argv, 2,
                           {"db", "host", "port", "workers", "web", "port-file", "progress-ms",
                            "executor", "slurm-dir", "slurm-partition", "slurm-account",
                            "slurm-time", "slurm-cpus", "slurm-sbatch", "slurm-vsl"},
                           {}));
        if (cmd == "demo")
            return cmd_demo(parse_args(
                argc, argv, 2, {"db", "host", "port", "workers", "web", "port-file", "progress-ms"},
                {"no-serve"}));
        if (cmd == "task") return cmd_task(parse_args(argc, argv, 2, {}, {}));
        if (cmd == "worker")
            return cmd_worker(parse_args(argc, argv, 2, {"db", "name", "parent", "progress-ms"},
                                         {"exit-when-idle"}));
        throw UsageError("unknown command '" + cmd + "'");
    } catch (const UsageError& e) {
        std::fprintf(stderr, "vsl: %s\n\n%s", e.what(), kUsage);
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vsl: %s\n", e.what());
        return 1;
    }
}

} // namespace vsl::service
