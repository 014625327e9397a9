#pragma once
// Who may write: on a loopback address anyone local; bound elsewhere, write routes need
// "Authorization: Bearer <token>", the token generated on first start and kept beside the
// database (PATH.token, mode 0600).
#include <string>

namespace vsl::service {

/// 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);

/// The token file of a database: "<db_path>.token".
std::string token_path(const std::string& db_path);

/// Reads the token file, creating it (32 random bytes as hex, mode 0600) when missing; fixes
/// its mode to 0600 if it had another. Throws std::runtime_error when it cannot.
std::string load_or_create_token(const std::string& path);

/// Compares in time independent of where the strings differ.
bool constant_time_equal(const std::string& a, const std::string& b);

} // namespace vsl::service
