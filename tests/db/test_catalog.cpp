#include "db/error.hpp"
#include "db/store.hpp"
#include "temp_db.hpp"

#include <catch2/catch.hpp>

using namespace vsl::db;

TEST_CASE("samples store metadata and packing blobs", "[db][samples]") {
    test::TempDb tmp;
    Store store(tmp.path());
    const auto job = store.insert_job({.kind = "prepare"});
    Blob packing(100'000);
    for (std::size_t i = 0; i < packing.size(); ++i) packing[i] = std::uint8_t(i * 31);
    const auto id = store.insert_sample({.job_id = job,
                                         .name = "dense-1",
                                         .metadata_json = R"({"n": 5000, "e0": 0.6})",
                                         .packing = packing});
    const auto loose = store.insert_sample({.name = "imported"});
    auto row = store.get_sample(id);
    REQUIRE(row);
    CHECK(row->job_id == job);
    CHECK(row->name == "dense-1");
    CHECK(row->metadata_json == R"({"e0":0.6,"n":5000})");
    CHECK(row->packing == packing);
    CHECK(row->created_ms > 0);
    auto other = store.get_sample(loose);
    REQUIRE(other);
    CHECK_FALSE(other->job_id);
    CHECK(other->packing.empty());
    CHECK(store.samples_of_job(job) == std::vector<std::int64_t>{id});
    CHECK_FALSE(store.get_sample(9999));
    CHECK_THROWS_AS(store.insert_sample({.job_id = 9999, .name = "x"}), Error); // FK
}

TEST_CASE("summaries are upserted per job", "[db][summaries]") {
    test::TempDb tmp;
    Store store(tmp.path());
    const auto job = store.insert_job({.kind = "k"});
    CHECK_FALSE(store.get_summary(job));
    store.put_summary(job, R"({"a": 1})");
    store.put_summary(job, R"({"b": [1, 2], "a": 2})");
    CHECK(store.get_summary(job) == std::optional<std::string>(R"({"a":2,"b":[1,2]})"));
    CHECK_THROWS_AS(store.put_summary(job, "nope"), std::invalid_argument);
    CHECK_THROWS_AS(store.put_summary(job + 1, "{}"), Error); // no such job
}

TEST_CASE("reference data insert, get, find, list, delete", "[db][references]") {
    test::TempDb tmp;
    Store store(tmp.path());
    NewReference ref{.name = "toyoura-dense-100kPa",
                     .columns = {"eps_a", "q", "eps_v"},
                     .units_json = R"({"q": "kPa", "eps_a": "-", "eps_v": "-"})",
                     .data = {{0, 0.01, 0.02}, {0, 150.5, 201.25}, {0, -0.001, 0.002}}};
    const auto id = store.insert_reference(ref);
    const auto other = store.insert_reference({.name = "a-loose", .columns = {"x"}, .data = {{}}});
    auto row = store.get_reference(id);
    REQUIRE(row);
    CHECK(row->info.name == ref.name);
    CHECK(row->info.columns == ref.columns);
    CHECK(row->info.units_json == R"({"eps_a":"-","eps_v":"-","q":"kPa"})");
    CHECK(row->info.rows == 3);
    CHECK(row->data == ref.data);
    auto found = store.find_reference("a-loose");
    REQUIRE(found);
    CHECK(found->info.id == other);
    CHECK(found->data == Columns{{}});
    CHECK_FALSE(store.find_reference("missing"));
    auto list = store.list_references();
    REQUIRE(list.size() == 2);
    CHECK(list[0].name == "a-loose"); // by name
    CHECK(list[1].rows == 3);
    CHECK_THROWS_AS(store.insert_reference(ref), Error); // names are unique
    CHECK_THROWS_AS(store.insert_reference({.name = "bad", .columns = {"a"}, .data = {}}),
                    std::invalid_argument);
    CHECK(store.delete_reference(id));
    CHECK_FALSE(store.get_reference(id));
    CHECK_FALSE(store.delete_reference(id));
    CHECK(store.list_references().size() == 1);
}
