#include "db/connection.hpp"
#include "db/error.hpp"
#include "db/migrations.hpp"
#include "db/store.hpp"
#include "temp_db.hpp"

#include <catch2/catch.hpp>

#include <set>

using namespace vsl::db;

namespace {
std::set<std::string> table_names(Connection& db) {
    std::set<std::string> names;
    Statement st = db.prepare("SELECT name FROM sqlite_schema WHERE type = 'table'");
    while (st.step()) names.insert(st.column<std::string>(0));
    return names;
}

const Migration test_steps[] = {
    {1, "create", "CREATE TABLE a (x INTEGER NOT NULL)"},
    {2, "add column", "ALTER TABLE a ADD COLUMN y TEXT NOT NULL DEFAULT 'v2'"},
    {3, "add table", "CREATE TABLE b (z INTEGER); INSERT INTO b SELECT x * 10 FROM a"},
};
} // namespace

TEST_CASE("migrations build the schema from an empty file and re-open idempotently",
          "[db][migrations]") {
    test::TempDb tmp;
    const int latest = static_cast<int>(migrations().size());
    {
        Store store(tmp.path());
        CHECK(store.schema_version() == latest);
        const auto tables = table_names(store.connection());
        for (const char* t : {"jobs", "campaigns", "checkpoints", "summaries", "samples", "series",
                              "series_chunks", "reference_sets", "reference_columns"}) {
            CHECK(tables.count(t) == 1);
        }
        store.insert_job({.kind = "triaxial"});
    }
    {
        Store again(tmp.path()); // no error re-running, data kept
        CHECK(again.schema_version() == latest);
        CHECK(again.count_jobs() == 1);
        CHECK(migrate(again.connection()) == latest);
        CHECK(again.integrity_check() == "ok");
    }
}

TEST_CASE("opening a database at version N upgrades it, keeping its data", "[db][migrations]") {
    test::TempDb tmp;
    {
        Connection db(tmp.path());
        CHECK(schema_version(db) == 0);
        CHECK(migrate(db, std::span(test_steps).first(1)) == 1);
        db.exec("INSERT INTO a (x) VALUES (1), (2)");
    }
    {
        Connection db(tmp.path());
        CHECK(schema_version(db) == 1);
        CHECK(migrate(db, test_steps) == 3);
        Statement st = db.prepare("SELECT x, y FROM a ORDER BY x");
        REQUIRE(st.step());
        CHECK(st.column<int>(0) == 1);
        CHECK(st.column<std::string>(1) == "v2");
        Statement b = db.prepare("SELECT sum(z) FROM b");
        REQUIRE(b.step());
        CHECK(b.column<int>(0) == 30);       // step 3 saw the data of step 1
        CHECK(migrate(db, test_steps) == 3); // idempotent
    }
}

TEST_CASE("each version of the real schema upgrades to the latest", "[db][migrations]") {
    const auto all = migrations();
    for (std::size_t n = 1; n < all.size(); ++n) {
        test::TempDb tmp;
        std::int64_t job = 0;
        {
            Connection db(tmp.path());
            REQUIRE(migrate(db, all.first(n)) == static_cast<int>(n));
            db.prepare("INSERT INTO jobs (kind, spec, created_ms, updated_ms) "
                       "VALUES ('old', '{}', 1, 1)")
                .run();
            job = db.last_insert_rowid();
        }
        Store store(tmp.path());
        CHECK(store.schema_version() == static_cast<int>(all.size()));
        auto row = store.get_job(job);
        REQUIRE(row);
        CHECK(row->kind == "old");
        store.write_series(job, "main", {"x"}, {{1.0, 2.0}});
        CHECK(store.read_series(job, "main")->data[0] == std::vector<double>{1.0, 2.0});
        CHECK(store.integrity_check() == "ok");
    }
}

TEST_CASE("a failing migration step leaves the database at its old version", "[db][migrations]") {
    test::TempDb tmp;
    Connection db(tmp.path());
    migrate(db, std::span(test_steps).first(1));
    const Migration broken[] = {test_steps[0],
                                {2, "ok", "CREATE TABLE c (x)"},
                                {3, "bad", "ALTER TABLE nope ADD COLUMN q"}};
    CHECK_THROWS_AS(migrate(db, broken), Error);
    CHECK(schema_version(db) == 1);
    CHECK(table_names(db).count("c") == 0); // step 2 was rolled back with step 3
}

TEST_CASE("a database newer than the program is refused", "[db][migrations]") {
    test::TempDb tmp;
    {
        Connection db(tmp.path());
        migrate(db, test_steps);
    }
    Connection db(tmp.path());
    CHECK_THROWS_AS(migrate(db, std::span(test_steps).first(2)), Error);
    const Migration gap[] = {{1, "a", "SELECT 1"}, {3, "c", "SELECT 1"}};
    CHECK_THROWS_AS(migrate(db, gap), Error);
}
