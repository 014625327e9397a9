#pragma once
// The store's timestamps: Unix epoch milliseconds (UTC).

#include <chrono>
#include <cstdint>

namespace vsl::db {

/// Now, in milliseconds since 1970-01-01T00:00:00Z.
inline std::int64_t unix_now_ms() {
    using namespace std::chrono;
    return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

} // namespace vsl::db
