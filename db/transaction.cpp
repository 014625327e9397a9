#include "db/transaction.hpp"

#include "db/connection.hpp"
#include "db/error.hpp"

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <utility>

namespace vsl::db {

namespace {
constexpr const char* savepoint_name = "vsl_savepoint";
}

Transaction::Transaction(Connection& connection) : connection_(&connection) {
    nested_ = connection.in_transaction();
    connection.exec(nested_ ? std::string("SAVEPOINT ") + savepoint_name : "BEGIN IMMEDIATE");
}

Transaction::Transaction(Transaction&& other) noexcept
    : connection_(std::exchange(other.connection_, nullptr)), nested_(other.nested_) {}

Transaction::~Transaction() {
    if (connection_ == nullptr) return;
    try {
        rollback();
    } catch (const std::exception& e) {
        // Some errors (e.g. I/O, full disk) already rolled back SQLite's transaction.
        spdlog::warn("vsl::db: rollback failed: {}", e.what());
    }
}

void Transaction::commit() {
    if (connection_ == nullptr) throw Error(SQLITE_MISUSE, "transaction is not active");
    connection_->exec(nested_ ? std::string("RELEASE ") + savepoint_name : "COMMIT");
    connection_ = nullptr;
}

void Transaction::rollback() {
    if (connection_ == nullptr) return;
    Connection* connection = std::exchange(connection_, nullptr);
    if (nested_) {
        connection->exec(std::string("ROLLBACK TO ") + savepoint_name + "; RELEASE " +
                         savepoint_name);
    } else if (connection->in_transaction()) {
        connection->exec("ROLLBACK");
    }
}

ReadTransaction::ReadTransaction(Connection& connection) {
    if (connection.in_transaction()) return;
    connection.exec("BEGIN");
    connection_ = &connection;
}

ReadTransaction::~ReadTransaction() {
    if (connection_ == nullptr || !connection_->in_transaction()) return;
    try {
        connection_->exec("COMMIT");
    } catch (const std::exception& e) {
        spdlog::warn("vsl::db: ending a read transaction failed: {}", e.what());
    }
}

} // namespace vsl::db
