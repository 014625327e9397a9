#pragma once
// Who may write: on a loopback address anyone local; bound elsewhere, write routes need
// "Authorization: Bearer <token>", the token generated on first start and kept beside the
// database (PATH.token, mode 0600).
#include <string>

namespace vsl::service {

/// Every address `host` resolves to (as the server's bind resolves it) is a loopback one:
/// decided by the addresses, not the text, so "127.evil.example" is not loopback.
bool is_loopback_host(const std::string& host);
/// `text` is a numeric IPv4 or IPv6 address in 127.0.0.0/8, ::1 or ::ffff:127.x (no lookup).
bool is_loopback_address(const std::string& text);

/// 32 random bytes as hex (the token, a session).
std::string random_hex(std::size_t bytes);

/// The token file of a database: "<db_path>.token".
std::string token_path(const std::string& db_path);

/// Reads the token file, creating it (32 random bytes as hex, mode 0600) when missing; fixes
/// its mode to 0600 if it had another. Throws std::runtime_error when it cannot.
std::string load_or_create_token(const std::string& path);

/// Compares in time independent of where the strings differ.
bool constant_time_equal(const std::string& a, const std::string& b);

} // namespace vsl::service
