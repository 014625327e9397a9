#include "db/connection.hpp"
#include "db/error.hpp"
#include "db/transaction.hpp"
#include "temp_db.hpp"

#include <catch2/catch.hpp>

#include <stdexcept>

using namespace vsl::db;

namespace {
std::int64_t count_rows(Connection& db) {
    Statement st = db.prepare("SELECT count(*) FROM t");
    st.step();
    return st.column<std::int64_t>(0);
}
void insert(Connection& db, int x) {
    db.prepare("INSERT INTO t VALUES (?1)").bind(1, x).run();
}
} // namespace

TEST_CASE("transaction commits", "[db][transaction]") {
    test::TempDb tmp;
    Connection db(tmp.path());
    db.exec("CREATE TABLE t (x INTEGER)");
    {
        Transaction tx(db);
        CHECK(db.in_transaction());
        CHECK_FALSE(tx.nested());
        insert(db, 1);
        insert(db, 2);
        tx.commit();
        CHECK_FALSE(tx.active());
    }
    CHECK_FALSE(db.in_transaction());
    Connection other(tmp.path()); // visible to another connection
    CHECK(count_rows(other) == 2);
}

TEST_CASE("transaction rolls back on exception, nothing written", "[db][transaction]") {
    test::TempDb tmp;
    Connection db(tmp.path());
    db.exec("CREATE TABLE t (x INTEGER)");
    insert(db, 0);
    try {
        Transaction tx(db);
        insert(db, 1);
        insert(db, 2);
        throw std::runtime_error("boom");
    } catch (const std::runtime_error&) {
    }
    CHECK_FALSE(db.in_transaction());
    CHECK(count_rows(db) == 1);
    Connection other(tmp.path());
    CHECK(count_rows(other) == 1);

    // Explicit rollback, then the destructor does nothing more.
    {
        Transaction tx(db);
        insert(db, 3);
        tx.rollback();
        CHECK_FALSE(tx.active());
        CHECK_THROWS_AS(tx.commit(), Error);
    }
    CHECK(count_rows(db) == 1);
}

TEST_CASE("nested transactions are savepoints", "[db][transaction]") {
    Connection db(":memory:");
    db.exec("CREATE TABLE t (x INTEGER)");
    {
        Transaction outer(db);
        insert(db, 1);
        {
            Transaction inner(db);
            CHECK(inner.nested());
            insert(db, 2);
            // not committed: only the inner part is undone
        }
        CHECK(count_rows(db) == 1);
        {
            Transaction inner(db);
            insert(db, 3);
            inner.commit();
        }
        CHECK(count_rows(db) == 2);
        outer.commit();
    }
    CHECK(count_rows(db) == 2);
    {
        Transaction outer(db);
        {
            Transaction inner(db);
            insert(db, 4);
            inner.commit();
        }
        // outer not committed: the committed inner savepoint goes too
    }
    CHECK(count_rows(db) == 2);
}

TEST_CASE("a moved transaction rolls back once", "[db][transaction]") {
    Connection db(":memory:");
    db.exec("CREATE TABLE t (x INTEGER)");
    {
        Transaction a(db);
        insert(db, 1);
        Transaction b(std::move(a));
        CHECK_FALSE(a.active());
        CHECK(b.active());
    }
    CHECK_FALSE(db.in_transaction());
    CHECK(count_rows(db) == 0);
}
