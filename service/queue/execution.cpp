#include "service/queue/execution.hpp"

#include "common/enum_names.hpp"

#include "db/error.hpp"
#include "jobs/pacer.hpp"
#include "jobs/runner.hpp"
#include "jobs/spec.hpp"

#include <spdlog/spdlog.h>

#include <map>
#include <thread>

namespace vsl::service {

namespace {

/// A store write that must not be lost to a briefly locked database.
template <class F>
auto with_retry(F&& f) {
    for (int attempt = 1;; ++attempt) {
        try {
            return f();
        } catch (const db::Error& e) {
            if (!e.is_busy() || attempt >= 5) throw;
            std::this_thread::sleep_for(std::chrono::milliseconds(200 * attempt));
        }
    }
}

/// Writes the series of a running job so far. `rows_stored` counts the rows this attempt wrote,
/// per series.
void write_series_so_far(db::Store& store, std::int64_t id, const std::vector<jobs::Series>& so_far,
                         std::map<std::string, std::size_t>& rows_stored) {
    try {
        auto tx = store.transaction();
        for (const jobs::Series& s : so_far) {
            const std::size_t rows = s.data.empty() ? 0 : s.data.front().size();
            const auto stored = rows_stored.find(s.name);
            if (rows == 0 || (stored != rows_stored.end() && stored->second == rows)) continue;
            if (stored == rows_stored.end()) {
                // the attempt's first write replaces what an earlier attempt left
                store.write_series(id, s.name, s.columns, s.data);
            } else {
                // series only grow: the rows since the last write
                db::Columns tail;
                for (const auto& column : s.data)
                    tail.emplace_back(column.begin() + static_cast<std::ptrdiff_t>(stored->second),
                                      column.end());
                store.append_series(id, s.name, s.columns, tail);
            }
            rows_stored[s.name] = rows;
        }
        tx.commit();
    } catch (const db::Error& e) {
        rows_stored.clear(); // rolled back: written whole again next time
        spdlog::warn("job {}: series so far not written: {}", id, e.what());
    }
}

/// A progress report to the store; a failed write is only logged (the next one will be).
void write_progress(db::Store& store, std::int64_t id, const jobs::Progress& p) {
    try {
        store.update_progress(id, std::clamp(p.fraction, 0.0, 1.0),
                              p.eta_s >= 0 ? std::optional<double>(p.eta_s) : std::nullopt,
                              p.stage);
    } catch (const db::Error& e) {
        spdlog::warn("job {}: progress not written: {}", id, e.what());
    }
}

} // namespace

std::optional<int> defaulted_snapshots(const jobs::JobSpec& spec, const db::JobRow& job) {
    if (!spec.test || spec.test->snapshots) return std::nullopt;
    return job.campaign_id ? 0 : jobs::default_snapshots;
}

void store_snapshot(db::Store& store, std::int64_t id, const jobs::SnapshotOutput& s) {
    const db::NewSnapshot row{
        s.record, s.axial_strain, s.time_s, s.end,
        std::span(reinterpret_cast<const std::uint8_t*>(s.bytes.data()), s.bytes.size())};
    try {
        with_retry([&] { return store.put_snapshot(id, row); });
    } catch (const db::Error& e) {
        spdlog::warn("job {}: snapshot at record {} not stored: {}", id, s.record, e.what());
    }
}

std::string stored_spec_reason(const std::string& what, const jobs::StoredSpecError& e) {
    return what + (e.not_json() ? " is not valid JSON: " : " is invalid: ") + e.what();
}

db::JobResult job_result(const jobs::JobOutput& out, const jobs::JobSpec& spec, std::int64_t id) {
    db::JobResult r;
    r.summary_json = out.summary.is_null() ? "{}" : out.summary.dump();
    for (const jobs::Series& s : out.series) r.series.push_back({s.name, s.columns, s.data});
    if (out.sample) {
        db::NewSample sample;
        sample.name = spec.name
                          ? *spec.name
                          : jobs::to_string(spec.kind) + " sample of job " + std::to_string(id);
        sample.metadata_json = out.sample->meta.is_null() ? "{}" : out.sample->meta.dump();
        sample.packing.assign(out.sample->state.begin(), out.sample->state.end());
        r.sample = std::move(sample);
    }
    return r;
}

std::string_view to_string(Outcome o) {
    static constexpr std::array<std::string_view, 6> names{"done",    "failed", "cancelled",
                                                           "stopped", "lost",   "deferred"};
    return enum_name(o, names);
}

ExecuteResult execute_job(db::Store& store, const db::JobRow& job, const ExecuteOptions& options) {
    const std::int64_t id = job.id;
    auto fail = [&](const std::string& reason) {
        with_retry([&] { return store.fail_job(id, reason); });
        return ExecuteResult{Outcome::failed, reason};
    };

    jobs::JobSpec spec;
    try {
        spec = jobs::parse_stored_spec(job.spec_json);
    } catch (const jobs::StoredSpecError& e) {
        return fail(stored_spec_reason("stored spec", e));
    }
    if (const auto n = defaulted_snapshots(spec, job)) spec.test->snapshots = *n;

    std::optional<std::string> resume;
    if (job.has_checkpoint) {
        if (auto blob = store.load_checkpoint(id)) resume.emplace(blob->begin(), blob->end());
    }

    jobs::Pacer progress_writes(options.progress_interval),
        cancel_polls(options.cancel_poll_interval);
    bool cancel_seen = false;
    jobs::JobHooks hooks;
    // A resumed job's progress starts where its last attempt left it: the run's own measure
    // restarts at its stage's start (a generation step's progress is read from the steps it
    // takes), and the stored progress must never go back.
    const double floor = resume ? std::clamp(job.progress, 0.0, 1.0) : 0.0;
    // the latest report: written when the job stops, its stage stored with the result
    jobs::Progress last{floor, -1, job.stage};
    hooks.progress = [&, floor](const jobs::Progress& given) {
        jobs::Progress p = given;
        p.fraction = std::max(p.fraction, floor);
        if (options.on_progress) options.on_progress(p);
        last = p;
        if (progress_writes.due()) write_progress(store, id, p);
    };
    jobs::Pacer series_writes(options.series_interval, false);
    std::map<std::string, std::size_t> rows_stored; // by this attempt, per series
    hooks.series = [&](const std::vector<jobs::Series>& so_far) {
        if (series_writes.due()) write_series_so_far(store, id, so_far, rows_stored);
    };
    hooks.cancelled = [&] {
        if (options.stop && options.stop->load()) return true;
        if (options.cancel && options.cancel->load()) return cancel_seen = true;
        if (!cancel_polls.due()) return false;
        try {
            cancel_seen = store.cancel_requested(id);
        } catch (const db::Error& e) {
            spdlog::warn("job {}: cancel flag not read: {}", id, e.what());
        }
        return cancel_seen;
    };
    hooks.checkpoint = [&](const std::string& bytes) {
        try {
            with_retry([&] {
                return store.save_checkpoint(
                    id,
                    std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
            });
        } catch (const db::Error& e) {
            spdlog::warn("job {}: checkpoint not saved: {}", id, e.what());
        }
    };
    hooks.snapshot = [&](const jobs::SnapshotOutput& s) { store_snapshot(store, id, s); };
    hooks.threads = options.threads;
    hooks.load_sample = [&](std::int64_t sample_id) {
        auto row = store.get_sample(sample_id);
        if (!row) throw std::out_of_range("no sample " + std::to_string(sample_id));
        jobs::SampleOutput s;
        s.state.assign(row->packing.begin(), row->packing.end());
        s.meta = nlohmann::json::parse(row->metadata_json);
        return s;
    };
    hooks.load_job_sample = [&](std::int64_t job_id) {
        const auto ids = store.samples_of_job(job_id);
        if (ids.empty()) throw std::out_of_range("job " + std::to_string(job_id) + " made none");
        return hooks.load_sample(ids.front());
    };

    if (resume) spdlog::info("job {}: resuming from its checkpoint (attempt {})", id, job.attempts);
    try {
        const jobs::JobOutput out = jobs::run_job(spec, hooks, resume ? &*resume : nullptr);
        db::JobResult result = job_result(out, spec, id);
        result.final_stage = last.stage;
        if (!with_retry([&] { return store.finish_job(id, result); }))
            return {Outcome::lost, "the job was no longer running when it finished"};
        return {Outcome::done, {}};
    } catch (const jobs::Cancelled&) {
        if (cancel_seen) {
            with_retry([&] { return store.cancel_job(id); });
            return {Outcome::cancelled, {}};
        }
        last.eta_s = -1;
        write_progress(store, id, last); // handed back: the next attempt starts from it (floor)
        return {Outcome::stopped, {}};
    } catch (const jobs::JobError& e) {
        return fail(e.what());
    } catch (const db::Error& e) {
        // A full disk is the machine's state, not the job's: the job waits for space.
        if (e.is_full()) return {Outcome::deferred, std::string("not stored: ") + e.what()};
        return fail(std::string("store error: ") + e.what());
    } catch (const std::invalid_argument& e) {
        // The engine refuses a setup it cannot run (e.g. a cell too small for its spheres).
        return fail(std::string("the engine refused the setup: ") + e.what());
    } catch (const std::exception& e) {
        return fail(std::string("internal error: ") + e.what());
    }
}

} // namespace vsl::service
