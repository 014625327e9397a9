// Writing a job's result (summary + series + sample) all or nothing.
#include "db/error.hpp"
#include "db/store.hpp"
#include "temp_db.hpp"

#include <catch2/catch.hpp>

#include <stdexcept>

using namespace vsl::db;

TEST_CASE("finish_job with a result writes everything in one transaction", "[db][results]") {
    test::TempDb tmp;
    Store store(tmp.path());
    const auto id = store.insert_job({.kind = "triaxial"});
    REQUIRE(store.claim_next_job("w"));
    JobResult result{
        .summary_json = R"({"q_peak": 123.5})",
        .series = {{"main", {"eps", "q"}, {{0, 0.01}, {0, 50}}}, {"cycles", {"n"}, {{1, 2, 3}}}},
        .sample = NewSample{.name = "dense", .packing = Blob{1, 2, 3}}};
    REQUIRE(store.finish_job(id, result));
    CHECK(store.get_job(id)->state == JobState::done);
    CHECK(store.get_summary(id) == std::optional<std::string>(R"({"q_peak":123.5})"));
    CHECK(store.series_info(id).size() == 2);
    const auto samples = store.samples_of_job(id);
    REQUIRE(samples.size() == 1);
    CHECK(store.get_sample(samples[0])->packing == Blob{1, 2, 3});
    // A second (stale) finish writes nothing.
    result.summary_json = R"({"q_peak": 0})";
    CHECK_FALSE(store.finish_job(id, result));
    CHECK(store.get_summary(id) == std::optional<std::string>(R"({"q_peak":123.5})"));
    CHECK(store.samples_of_job(id).size() == 1);
}

TEST_CASE("a failure while writing a result leaves nothing half-written", "[db][results]") {
    test::TempDb tmp;
    Store store(tmp.path());
    const auto id = store.insert_job({.kind = "triaxial"});
    REQUIRE(store.claim_next_job("w"));
    // Already stored before the failed attempt: must survive it.
    store.write_series(id, "main", {"old"}, {{42.0}});
    store.put_summary(id, R"({"partial": true})");

    SECTION("bad series data in the middle") {
        JobResult result{.summary_json = R"({"final": true})",
                         .series = {{"main", {"eps"}, {{1, 2}}}, {"bad", {"a", "b"}, {{1}, {}}}},
                         .sample = NewSample{.name = "s"}};
        CHECK_THROWS_AS(store.finish_job(id, result), std::invalid_argument);
    }
    SECTION("invalid sample metadata at the end") {
        JobResult result{.summary_json = R"({"final": true})",
                         .series = {{"main", {"eps"}, {{1, 2}}}},
                         .sample = NewSample{.name = "s", .metadata_json = "{oops"}};
        CHECK_THROWS_AS(store.finish_job(id, result), std::invalid_argument);
    }
    SECTION("an exception of the caller inside its own transaction") {
        try {
            auto tx = store.transaction();
            store.write_series(id, "main", {"eps"}, {{1, 2}});
            store.insert_sample({.job_id = id, .name = "s"});
            CHECK(store.finish_job(id, R"({"final": true})"));
            throw std::runtime_error("crash before commit");
        } catch (const std::runtime_error&) {
        }
    }
    CHECK_FALSE(store.connection().in_transaction());
    auto job = store.get_job(id);
    CHECK(job->state == JobState::running);
    CHECK(store.get_summary(id) == std::optional<std::string>(R"({"partial":true})"));
    auto main = store.read_series(id, "main");
    REQUIRE(main);
    CHECK(main->columns == std::vector<std::string>{"old"});
    CHECK(main->data == Columns{{42.0}});
    CHECK(store.series_info(id).size() == 1);
    CHECK(store.samples_of_job(id).empty());
    CHECK(store.integrity_check() == "ok");
    // And the job can still be finished properly afterwards.
    CHECK(store.finish_job(id, JobResult{.summary_json = "{}"}));
}
