#include "db/connection.hpp"
#include "db/error.hpp"
#include "temp_db.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace vsl::db;

TEST_CASE("statement binds and reads back every type", "[db][statement]") {
    test::TempDb tmp;
    Connection db(tmp.path());
    db.exec("CREATE TABLE t (i INTEGER, r REAL, s TEXT, b BLOB, n)");
    const Blob bytes{0x00, 0xff, 0x10, 0x00, 0x7f}; // embedded zero bytes
    const std::string text("a\0b 'quoted' ; DROP TABLE t", 26);
    {
        Statement ins = db.prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4, ?5)");
        ins.bind(1, std::int64_t{-9'007'199'254'740'993})
            .bind(2, 0.1)
            .bind(3, text)
            .bind(4, bytes)
            .bind_null(5);
        ins.run();
        // Reuse (run() rewinds) with other values, incl. an empty blob and empty text.
        ins.bind_all(std::numeric_limits<std::int64_t>::max(), -1.25e-300, std::string(), Blob{},
                     std::optional<double>{});
        ins.run();
        // int, literal and bool overloads.
        ins.bind_all(7, std::numeric_limits<double>::infinity(), "lit", Blob{1}, true);
        ins.run();
    }
    Statement sel = db.prepare("SELECT i, r, s, b, n, typeof(b), typeof(s) FROM t ORDER BY rowid");
    REQUIRE(sel.step());
    CHECK(sel.column<std::int64_t>(0) == -9'007'199'254'740'993);
    CHECK(sel.column<double>(1) == 0.1);
    CHECK(sel.column<std::string>(2) == text);
    CHECK(sel.column<Blob>(3) == bytes);
    CHECK(sel.column_is_null(4));
    CHECK_FALSE(sel.column<std::optional<std::int64_t>>(4).has_value());
    REQUIRE(sel.step());
    CHECK(sel.column<std::int64_t>(0) == std::numeric_limits<std::int64_t>::max());
    CHECK(sel.column<double>(1) == -1.25e-300);
    CHECK(sel.column<std::string>(2).empty());
    CHECK(sel.column<std::string>(5) == "blob"); // zero-length blob, not NULL
    CHECK(sel.column<std::string>(6) == "text"); // empty text, not NULL
    CHECK(sel.column<Blob>(3).empty());
    CHECK(sel.column_is_null(4));
    REQUIRE(sel.step());
    CHECK(sel.column<int>(0) == 7);
    CHECK(std::isinf(sel.column<double>(1)));
    CHECK(sel.column<std::string>(2) == "lit");
    CHECK(sel.column<Blob>(3) == Blob{1});
    CHECK(sel.column<bool>(4));
    CHECK_FALSE(sel.step());
}

TEST_CASE("errors carry the SQLite message and the SQL", "[db][statement]") {
    Connection db(":memory:");
    db.exec("CREATE TABLE t (x INTEGER NOT NULL UNIQUE)");
    try {
        db.prepare("SELEC x FROM t");
        FAIL("no exception");
    } catch (const Error& e) {
        CHECK(e.sql() == "SELEC x FROM t");
        CHECK_THAT(e.message(), Catch::Contains("syntax error"));
        CHECK_THAT(std::string(e.what()), Catch::Contains("SELEC x FROM t"));
    }
    Statement ins = db.prepare("INSERT INTO t VALUES (?1)");
    ins.bind(1, 1).run();
    ins.reset();
    try {
        ins.run(); // duplicate
        FAIL("no exception");
    } catch (const Error& e) {
        CHECK(e.is_constraint());
        CHECK(e.sql() == "INSERT INTO t VALUES (?1)");
    }
    CHECK_THROWS_AS(ins.bind(2, 1), Error);                   // no parameter 2
    CHECK_THROWS_AS(db.prepare("SELECT 1; SELECT 2"), Error); // one statement only
    CHECK_THROWS_AS(db.exec("INSERT INTO t VALUES (NULL)"), Error);
    CHECK_THROWS_AS(Connection("/nonexistent-dir/x.db"), Error);
}

TEST_CASE("cached statements are reused, reset and safe to nest", "[db][statement]") {
    Connection db(":memory:");
    db.exec("CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1), (2), (3)");
    const char* sql = "SELECT x FROM t WHERE x >= ?1 ORDER BY x";
    sqlite3_stmt* first = nullptr;
    {
        auto st = db.cached(sql);
        first = st->handle();
        st->bind(1, 2);
        REQUIRE(st->step()); // left mid-iteration on purpose
        {
            auto nested = db.cached(sql); // same SQL while borrowed: a separate statement
            CHECK(nested->handle() != first);
            CHECK_FALSE(nested->step()); // bindings are NULL: x >= NULL matches nothing
        }
        CHECK(st->column<int>(0) == 2);
    }
    auto again = db.cached(sql);
    CHECK(again->handle() == first); // the last one given back is taken first
    again->bind(1, 1);
    int n = 0;
    while (again->step()) ++n;
    CHECK(n == 3); // starts from the beginning: it was reset when returned
}

TEST_CASE("connection is configured: WAL, foreign keys, busy timeout, synchronous", "[db]") {
    test::TempDb tmp;
    Connection db(tmp.path(), {.busy_timeout = std::chrono::milliseconds(10'000)});
    auto pragma = [&](const char* sql) {
        Statement st = db.prepare(sql);
        REQUIRE(st.step());
        return st.column<std::string>(0);
    };
    CHECK(pragma("PRAGMA journal_mode") == "wal");
    CHECK(pragma("PRAGMA foreign_keys") == "1");
    CHECK(pragma("PRAGMA busy_timeout") == "10000");
    CHECK(pragma("PRAGMA synchronous") == "1"); // NORMAL
    Connection moved = std::move(db);
    CHECK(moved.handle() != nullptr);
    CHECK(db.handle() == nullptr);
}
