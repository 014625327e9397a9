#pragma once
// Versioned schema migrations, tracked in PRAGMA user_version.

#include <span>
#include <string_view>

namespace vsl::db {

class Connection;

/// One schema step: after it runs, PRAGMA user_version == version.
struct Migration {
    int version;             ///< 1, 2, 3 ... consecutive
    std::string_view name;   ///< short description
    std::string_view script; ///< SQL run as a whole (no parameters)
};

/// The store's schema, oldest step first. Never edit a released step; append a new one.
std::span<const Migration> migrations();

/// The database's PRAGMA user_version (0 for a new file).
int schema_version(Connection& connection);

/// Brings the database to the last version of `steps`: in one IMMEDIATE transaction, runs each
/// step newer than the current version and sets user_version. A no-op at the latest version,
/// safe when several processes open the same file at once. Throws Error if the database is
/// newer than `steps` (an older program must not write it) or `steps` is not 1, 2, 3 ...
/// Returns the version after migrating.
int migrate(Connection& connection, std::span<const Migration> steps = migrations());

} // namespace vsl::db
