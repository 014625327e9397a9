#include "db/statement.hpp"

#include "db/error.hpp"

#include <sqlite3.h>

#include <cctype>
#include <utility>

namespace vsl::db {

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db), sql_(sql) {
    const char* tail = nullptr;
    const int rc =
        sqlite3_prepare_v2(db, sql_.c_str(), static_cast<int>(sql_.size() + 1), &stmt_, &tail);
    if (rc != SQLITE_OK) detail::throw_error(db, rc, sql_);
    if (stmt_ == nullptr) throw Error(SQLITE_MISUSE, "empty SQL statement", sql_);
    while (tail != nullptr && *tail != '\0' && std::isspace(static_cast<unsigned char>(*tail))) {
        ++tail;
    }
    if (tail != nullptr && *tail != '\0' && *tail != ';') {
        sqlite3_finalize(stmt_);
        stmt_ = nullptr;
        throw Error(SQLITE_MISUSE, "more than one SQL statement in a Statement", sql_);
    }
}

Statement::~Statement() {
    sqlite3_finalize(stmt_);
}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(std::exchange(other.stmt_, nullptr)), sql_(std::move(other.sql_)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
    if (this != &other) {
        sqlite3_finalize(stmt_);
        db_ = other.db_;
        stmt_ = std::exchange(other.stmt_, nullptr);
        sql_ = std::move(other.sql_);
    }
    return *this;
}

void Statement::check_bind(int rc) const {
    if (rc != SQLITE_OK) detail::throw_error(db_, rc, sql_);
}

Statement& Statement::bind(int index, std::int64_t value) {
    check_bind(sqlite3_bind_int64(stmt_, index, value));
    return *this;
}

Statement& Statement::bind(int index, double value) {
    check_bind(sqlite3_bind_double(stmt_, index, value));
    return *this;
}

Statement& Statement::bind(int index, std::string_view text) {
    // A null data pointer would bind NULL; an empty string_view must bind ''.
    check_bind(sqlite3_bind_text64(stmt_, index, text.data() != nullptr ? text.data() : "",
                                   text.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
    return *this;
}

Statement& Statement::bind(int index, std::span<const std::uint8_t> bytes) {
    if (bytes.empty()) {
        check_bind(sqlite3_bind_zeroblob(stmt_, index, 0));
    } else {
        check_bind(sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT));
    }
    return *this;
}

Statement& Statement::bind(int index, std::nullptr_t) {
    check_bind(sqlite3_bind_null(stmt_, index));
    return *this;
}

bool Statement::step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    // Rewind so that the statement (e.g. a cached one) is usable again after the error.
    sqlite3_reset(stmt_);
    detail::throw_error(db_, rc, sql_);
}

void Statement::run() {
    while (step()) {
    }
    sqlite3_reset(stmt_);
}

void Statement::reset() {
    sqlite3_reset(stmt_);
}

void Statement::clear_bindings() {
    sqlite3_clear_bindings(stmt_);
}

int Statement::column_count() const {
    return sqlite3_column_count(stmt_);
}

bool Statement::column_is_null(int index) const {
    return sqlite3_column_type(stmt_, index) == SQLITE_NULL;
}

std::int64_t Statement::column_int64(int index) const {
    return sqlite3_column_int64(stmt_, index);
}

double Statement::column_double(int index) const {
    return sqlite3_column_double(stmt_, index);
}

std::string Statement::column_text(int index) const {
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, index));
    const int size = sqlite3_column_bytes(stmt_, index);
    return text != nullptr ? std::string(text, static_cast<std::size_t>(size)) : std::string();
}

std::span<const std::uint8_t> Statement::column_bytes(int index) const {
    const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, index));
    const int size = sqlite3_column_bytes(stmt_, index);
    if (data == nullptr) return {};
    return {data, static_cast<std::size_t>(size)};
}

Blob Statement::column_blob(int index) const {
    const auto bytes = column_bytes(index);
    return Blob(bytes.begin(), bytes.end());
}

} // namespace vsl::db
