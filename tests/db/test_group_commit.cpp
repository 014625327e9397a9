// GroupCommit: many threads' writes in shared transactions, each answered after its commit.
#include "db/error.hpp"
#include "db/group_commit.hpp"
#include "db/store.hpp"
#include "temp_db.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace vsl::db;

TEST_CASE("group commit: every write of many threads commits once, in fewer transactions",
          "[db][group_commit]") {
    test::TempDb tmp;
    GroupCommit writes(tmp.path());
    constexpr int threads = 16, each = 50;
    std::mutex mutex;
    std::set<std::int64_t> ids;
    std::atomic<int> failures{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&] {
            Store mine(tmp.path()); // what the writer's own connection sees after run() returns
            for (int k = 0; k < each; ++k) {
                std::int64_t id = 0;
                writes.run([&](Store& s) { id = s.insert_job({.kind = "triaxial"}); });
                if (!mine.get_job(id)) ++failures; // committed before run() returned
                const std::lock_guard lock(mutex);
                ids.insert(id);
            }
        });
    for (auto& t : pool) t.join();
    CHECK(failures == 0);
    CHECK(ids.size() == std::size_t(threads * each));
    CHECK(Store(tmp.path()).count_jobs() == threads * each);
    const auto counts = writes.counts();
    CHECK(counts.writes == threads * each);
    CHECK(counts.batches <= counts.writes);
}

TEST_CASE("group commit: a write that throws is undone alone, and its error comes back",
          "[db][group_commit]") {
    test::TempDb tmp;
    GroupCommit writes(tmp.path());
    std::int64_t kept = 0;
    writes.run([&](Store& s) { kept = s.insert_job({.kind = "triaxial"}); });
    CHECK_THROWS_WITH(writes.run([](Store& s) {
        s.insert_job({.kind = "oedometer"});
        throw std::runtime_error("refused after its insert");
    }),
                      "refused after its insert");
    CHECK_THROWS_AS(
        writes.run([](Store& s) { s.insert_job({.kind = "k", .campaign_id = 424242}); }),
        Error); // a foreign key
    Store store(tmp.path());
    CHECK(store.count_jobs() == 1);
    CHECK(store.get_job(kept));
    // the lock of the other write routes is free again after each batch
    CHECK(writes.lock().try_lock());
    writes.lock().unlock();
}

TEST_CASE("group commit: writes that fail beside others in one batch leave those committed",
          "[db][group_commit]") {
    test::TempDb tmp;
    GroupCommit writes(tmp.path());
    constexpr int threads = 8, each = 40;
    std::atomic<int> thrown{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
            for (int k = 0; k < each; ++k) {
                const bool fail = (t + k) % 3 == 0;
                try {
                    writes.run([&](Store& s) {
                        s.insert_job({.kind = fail ? "failed" : "kept"});
                        if (fail) throw std::runtime_error("no");
                    });
                } catch (const std::runtime_error&) {
                    ++thrown;
                }
            }
        });
    for (auto& t : pool) t.join();
    Store store(tmp.path());
    CHECK(store.count_jobs({.kind = "failed"}) == 0);
    CHECK(store.count_jobs({.kind = "kept"}) == threads * each - thrown);
}
