// Several threads, each with its own Store (own connection), on one file.
#include "db/store.hpp"
#include "temp_db.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

using namespace vsl::db;

namespace {
/// Catch2 assertions are not thread-safe: worker threads report failures by throwing.
void expect(bool condition, const char* what) {
    if (!condition) throw std::runtime_error(what);
}

/// prefix + number (spelled out: GCC 12 gives a false -Wrestrict for "literal" + std::string).
std::string numbered(const char* prefix, std::int64_t n) {
    std::string s = prefix;
    s += std::to_string(n);
    return s;
}

/// Runs body(t) on n threads; rethrows the first exception of any of them.
template <class F>
void run_threads(int n, F body) {
    std::vector<std::thread> threads;
    std::mutex mutex;
    std::exception_ptr error;
    for (int t = 0; t < n; ++t) {
        threads.emplace_back([&, t] {
            try {
                body(t);
            } catch (...) {
                const std::lock_guard lock(mutex);
                if (!error) error = std::current_exception();
            }
        });
    }
    for (auto& th : threads) th.join();
    if (error) std::rethrow_exception(error);
}
} // namespace

TEST_CASE("8 threads claiming 200 jobs: each job is claimed exactly once", "[db][concurrency]") {
    test::TempDb tmp;
    Store setup(tmp.path());
    {
        auto tx = setup.transaction();
        for (int i = 0; i < 200; ++i) setup.insert_job({.kind = "k", .priority = i % 3});
        tx.commit();
    }
    std::vector<std::vector<std::int64_t>> claimed(8);
    run_threads(8, [&](int t) {
        Store store(tmp.path());
        const std::string worker = numbered("w", t);
        while (auto job = store.claim_next_job(worker)) {
            expect(job->worker == worker, "claimed job has another worker");
            claimed[t].push_back(job->id);
            store.update_progress(job->id, 0.5, {}, "half");
            if (job->id % 7 == 0) store.save_checkpoint(job->id, Blob(1000, std::uint8_t(t)));
        }
    });
    std::vector<std::int64_t> all;
    for (const auto& ids : claimed) all.insert(all.end(), ids.begin(), ids.end());
    std::sort(all.begin(), all.end());
    CHECK(all.size() == 200);
    CHECK(std::adjacent_find(all.begin(), all.end()) == all.end()); // no job twice
    CHECK(std::set<std::int64_t>(all.begin(), all.end()).size() == 200);
    CHECK(setup.count_jobs({.states = {JobState::running}}) == 200);
    for (const auto& job : setup.list_jobs()) {
        CHECK(job.attempts == 1);
        CHECK(job.progress == 0.5);
        // The stored worker is the thread that got it back from claim_next_job.
        const int t = std::stoi(job.worker.value().substr(1));
        CHECK(std::count(claimed[t].begin(), claimed[t].end(), job.id) == 1);
    }
    CHECK(setup.integrity_check() == "ok");
}

TEST_CASE("500 inserts from 16 threads: 500 distinct ids, none lost", "[db][concurrency]") {
    test::TempDb tmp;
    Store setup(tmp.path());
    std::vector<std::vector<std::int64_t>> ids(16);
    run_threads(16, [&](int t) {
        Store store(tmp.path());
        for (int i = t; i < 500; i += 16) {
            std::string spec = R"({"i":)";
            spec += std::to_string(i);
            spec += '}';
            ids[t].push_back(store.insert_job({.kind = "k", .spec_json = spec}));
        }
    });
    std::set<std::int64_t> distinct;
    std::size_t total = 0;
    for (const auto& v : ids) {
        total += v.size();
        distinct.insert(v.begin(), v.end());
    }
    CHECK(total == 500);
    CHECK(distinct.size() == 500);
    CHECK(setup.count_jobs() == 500);
    std::set<std::string> specs;
    for (const auto& job : setup.list_jobs()) {
        CHECK(distinct.count(job.id) == 1);
        specs.insert(job.spec_json);
    }
    CHECK(specs.size() == 500); // every thread's row is there, with its own content
    CHECK(setup.integrity_check() == "ok");
}

TEST_CASE("concurrent writers of series and results, with readers", "[db][concurrency]") {
    test::TempDb tmp;
    Store setup(tmp.path());
    for (int i = 0; i < 32; ++i) setup.insert_job({.kind = "k"});
    run_threads(8, [&](int t) {
        Store store(tmp.path());
        if (t < 2) { // readers
            for (int k = 0; k < 50; ++k) {
                for (const auto& job : store.list_jobs({.states = {JobState::done}})) {
                    auto s = store.read_series(job.id, "main");
                    // A done job always has its series: both are written in one transaction.
                    expect(s.has_value(), "done job without its series");
                    expect(s->data[0].size() == 20'000, "series incomplete");
                }
            }
            return;
        }
        while (auto job = store.claim_next_job(numbered("w", t))) {
            std::vector<double> x(20'000);
            for (std::size_t i = 0; i < x.size(); ++i) x[i] = double(job->id) + double(i);
            JobResult result{.summary_json = R"({"ok":true})",
                             .series = {{"main", {"x", "y"}, {x, x}}},
                             .sample = NewSample{.name = numbered("s", job->id)}};
            expect(store.finish_job(job->id, result), "finish_job refused a running job");
        }
    });
    CHECK(setup.count_jobs({.states = {JobState::done}}) == 32);
    for (const auto& job : setup.list_jobs()) {
        auto s = setup.read_series(job.id, "main", {"y"}, 19'999);
        REQUIRE(s);
        CHECK(s->data[0] == std::vector<double>{double(job.id) + 19'999.0});
        CHECK(setup.samples_of_job(job.id).size() == 1);
    }
    CHECK(setup.integrity_check() == "ok");
}

TEST_CASE("16 stores opening one new file at once all open it, in WAL mode", "[db][concurrency]") {
    // Two `vsl run` processes started together on a new database: the second stopped with
    // "database is locked" at PRAGMA journal_mode = WAL, for SQLite does not call the busy
    // handler for the conversion to WAL.
    for (int round = 0; round < 5; ++round) {
        test::TempDb tmp;
        std::atomic<int> ready{0};
        run_threads(16, [&](int) {
            ready.fetch_add(1);
            while (ready.load() < 16) std::this_thread::yield();
            Store store(tmp.path());
            auto mode = store.connection().prepare("PRAGMA journal_mode");
            expect(mode.step() && mode.column_text(0) == "wal", "not in WAL mode");
        });
    }
}
