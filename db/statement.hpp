#pragma once
// vsl::db::Statement: one prepared SQLite statement (RAII over sqlite3_stmt).

#include "db/blob.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

struct sqlite3;
struct sqlite3_stmt;

namespace vsl::db {

/// A prepared statement. Values are only ever passed by binding (indices start at 1); SQL
/// text is never assembled from values. Move-only; belongs to the thread of its Connection.
///
///     Statement st(db, "SELECT name FROM samples WHERE id = ?1");
///     st.bind(1, id);
///     while (st.step()) names.push_back(st.column<std::string>(0));
class Statement {
  public:
    /// Prepares exactly one SQL statement; throws Error on a syntax error or trailing SQL.
    Statement(sqlite3* db, std::string_view sql);
    ~Statement();
    Statement(Statement&& other) noexcept;
    Statement& operator=(Statement&& other) noexcept;
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;

    Statement& bind(int index, std::int64_t value);
    Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
    Statement& bind(int index, bool value) { return bind(index, static_cast<std::int64_t>(value)); }
    /// NaN is stored by SQLite as NULL, and -0.0 as 0 (store exact bits in a BLOB instead).
    Statement& bind(int index, double value);
    Statement& bind(int index, std::string_view text);
    Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
    Statement& bind(int index, const std::string& text) {
        return bind(index, std::string_view(text));
    }
    /// A BLOB; an empty span binds a zero-length BLOB (not NULL).
    Statement& bind(int index, std::span<const std::uint8_t> bytes);
    Statement& bind(int index, const Blob& bytes) {
        return bind(index, std::span<const std::uint8_t>(bytes));
    }
    Statement& bind(int index, std::nullptr_t);
    Statement& bind_null(int index) { return bind(index, nullptr); }
    /// std::nullopt binds NULL.
    template <class T>
    Statement& bind(int index, const std::optional<T>& value) {
        return value ? bind(index, *value) : bind(index, nullptr);
    }
    /// Binds the arguments to parameters 1, 2, ...
    template <class... Args>
    Statement& bind_all(const Args&... args) {
        int index = 0;
        (bind(++index, args), ...);
        return *this;
    }

    /// Advances; true when a result row is available, false when the statement is done.
    bool step();
    /// Steps until done, discarding any rows, then rewinds (bindings kept) for the next run.
    void run();
    /// Rewinds so the statement can run again; bindings are kept.
    void reset();
    /// Sets all parameters back to NULL.
    void clear_bindings();

    int column_count() const;
    bool column_is_null(int index) const;
    std::int64_t column_int64(int index) const;
    double column_double(int index) const;
    std::string column_text(int index) const;
    Blob column_blob(int index) const;
    /// Bytes of a BLOB column, valid until the next step/reset of this statement.
    std::span<const std::uint8_t> column_bytes(int index) const;

    /// Typed getter (0-based index): std::int64_t, int, bool, double, std::string, Blob, or
    /// std::optional of those (std::nullopt for NULL).
    template <class T>
    T column(int index) const {
        if constexpr (is_optional<T>::value) {
            if (column_is_null(index)) return std::nullopt;
            return column<typename T::value_type>(index);
        } else if constexpr (std::is_same_v<T, bool>) {
            return column_int64(index) != 0;
        } else if constexpr (std::is_integral_v<T>) {
            return static_cast<T>(column_int64(index));
        } else if constexpr (std::is_same_v<T, double>) {
            return column_double(index);
        } else if constexpr (std::is_same_v<T, std::string>) {
            return column_text(index);
        } else {
            static_assert(std::is_same_v<T, Blob>, "unsupported column type");
            return column_blob(index);
        }
    }

    const std::string& sql() const noexcept { return sql_; }
    sqlite3_stmt* handle() const noexcept { return stmt_; }

  private:
    template <class T>
    struct is_optional : std::false_type {};
    template <class T>
    struct is_optional<std::optional<T>> : std::true_type {};

    void check_bind(int rc) const;

    sqlite3* db_ = nullptr;
    sqlite3_stmt* stmt_ = nullptr;
    std::string sql_;
};

} // namespace vsl::db
