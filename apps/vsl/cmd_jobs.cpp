// `vsl validate`, `vsl run` and `vsl show`: one job's spec, one job run here, one stored job.
#include "analysis/reference_csv.hpp"
#include "analysis/text_plot.hpp"
#include "analysis/vtk.hpp"
#include "apps/vsl/commands.hpp"
#include "apps/vsl/progress.hpp"
#include "jobs/spec.hpp"
#include "service/http/api.hpp"
#include "service/queue/execution.hpp"
#include "service/queue/snapshots.hpp"
#include "service/queue/submit.hpp"
#include "service/queue/worker.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <unistd.h>

namespace vsl::cli {

using nlohmann::json;
namespace fs = std::filesystem;
using namespace vsl::service; // the service's pieces these commands drive
using namespace vsl::analysis;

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

namespace {

/// The job's sample (its stored sample, else its latest checkpoint), or nullopt with the reason
/// printed.
std::optional<JobSnapshot> snapshot_or_say_why(db::Store& store, const db::JobRow& job) {
    std::string why;
    std::optional<JobSnapshot> snap;
    try {
        snap = job_snapshot(store, job, why);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vsl: job %lld: its stored state cannot be read: %s\n",
                     static_cast<long long>(job.id), e.what());
        return std::nullopt;
    }
    if (!snap) std::fprintf(stderr, "vsl: %s\n", why.c_str());
    return snap;
}

/// The times of a ParaView series: the axial strain where it grows from state to state (a
/// monotonic test: ParaView's time slider then reads eps1), else seconds since the loading
/// started (a cyclic test's strain goes back and forth, which ParaView would reorder), else the
/// index (a job with one state that is no stored snapshot).
std::vector<double> series_times(const std::vector<SnapshotEntry>& entries, const char*& what) {
    std::vector<double> strain, time;
    for (const auto& e : entries) {
        if (!e.stored) break;
        strain.push_back(e.stored->axial_strain);
        time.push_back(e.stored->time_s);
    }
    if (strain.size() != entries.size()) {
        what = "index";
        std::vector<double> index(entries.size());
        for (std::size_t k = 0; k < index.size(); ++k) index[k] = double(k);
        return index;
    }
    const bool grows =
        std::adjacent_find(strain.begin(), strain.end(), std::greater_equal<>()) == strain.end();
    what = grows ? "axial strain" : "time since the loading started (s)";
    return grows ? strain : time;
}

/// `vsl show ID --vtk DIR`: each of the job's snapshots as DIR/job-ID-NNN-particles.vtu and
/// -contacts.vtu, the series as job-ID-particles.pvd and -contacts.pvd (ParaView), and its
/// latest state as job-ID-particles.vtu and -contacts.vtu.
int write_vtk(db::Store& store, const db::JobRow& job, const std::string& dir) {
    const auto snap = snapshot_or_say_why(store, job);
    if (!snap) return 1;
    fs::create_directories(dir);
    const std::string name = "job-" + std::to_string(job.id);
    const std::string stem = (fs::path(dir) / name).string();
    auto write = [](const std::string& path, const std::string& text) {
        write_text(path, text);
        std::printf("%s\n", path.c_str());
    };
    std::string why;
    const auto entries = job_snapshots(store, job, why);
    const char* time_is = "";
    const std::vector<double> times = series_times(entries, time_is);
    std::vector<PvdEntry> particles, contacts;
    for (std::size_t k = 0; k < entries.size(); ++k) {
        std::optional<SnapshotView> read;
        try {
            read = snapshot_view(store, job, entries, k);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "vsl: job %lld: %s cannot be read: %s\n",
                         static_cast<long long>(job.id), entries[k].source.c_str(), e.what());
            return 1;
        }
        const SnapshotView& v = *read;
        char tag[24];
        std::snprintf(tag, sizeof tag, "-%03zu", k);
        const std::string file = name + tag;
        write(stem + tag + "-particles.vtu", particles_vtu(v.snap.snapshot, &v.displacement));
        write(stem + tag + "-contacts.vtu", contacts_vtu(v.snap.snapshot));
        particles.push_back({times[k], file + "-particles.vtu"});
        contacts.push_back({times[k], file + "-contacts.vtu"});
    }
    write(stem + "-particles.pvd", pvd_collection(particles));
    write(stem + "-contacts.pvd", pvd_collection(contacts));
    write(stem + "-particles.vtu", particles_vtu(snap->snapshot));
    write(stem + "-contacts.vtu", contacts_vtu(snap->snapshot));
    std::fprintf(stderr,
                 "vsl: job %lld: %zu states in the .pvd series (time: %s); the latest, %zu spheres "
                 "and %zu contacts, from the %s\n",
                 static_cast<long long>(job.id), entries.size(), time_is,
                 snap->snapshot.position.size(), snap->snapshot.contacts.size(),
                 snap->source.c_str());
    return 0;
}

/// `vsl show ID --packing FILE`: the job's sample as packing text (positions, radii, cell; no
/// contact history), the format other codes read (engine/packing_io.hpp).
int write_packing(db::Store& store, const db::JobRow& job, const std::string& path) {
    const auto snap = snapshot_or_say_why(store, job);
    if (!snap) return 1;
    write_text(path, format_packing(jobs::packing_of(snap->snapshot),
                                    "vsl job " + std::to_string(job.id) + ": " + snap->source));
    std::fprintf(stderr, "vsl: job %lld: %zu spheres from the %s -> %s\n",
                 static_cast<long long>(job.id), snap->snapshot.radius.size(), snap->source.c_str(),
                 path.c_str());
    return 0;
}

} // namespace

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
    if (a.options.count("vtk")) return write_vtk(store, *job, a.options.at("vtk"));
    if (a.options.count("packing")) return write_packing(store, *job, a.options.at("packing"));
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
    if (job->snapshots > 0)
        std::printf("snapshots: %lld of its test (export with --vtk DIR: a .pvd series)\n",
                    static_cast<long long>(job->snapshots));
    return 0;
}

} // namespace vsl::cli
