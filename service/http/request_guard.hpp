#pragma once
// What a request must be before a write route runs, so that a web page the user opens on any
// other site cannot drive the service from their browser: a JSON (or a route's documented
// text/csv) body, which a plain form or a no-cors fetch cannot send; no foreign Origin; on a
// loopback service, a Host that names loopback (a DNS-rebound name does not). Who may write at
// all (token, session cookie) is Api::handle's.
#include "service/http/http.hpp"

#include <optional>
#include <string>

namespace vsl::service {

/// ApiError 415 unless the Content-Type's media type is `media_type` (parameters ignored).
void check_content_type(const Request& r, const std::string& media_type);
/// ApiError 403 when the request comes from a page of another origin: an Origin that is not
/// http(s)://<Host>, or Sec-Fetch-Site "cross-site".
void check_same_origin(const Request& r);
/// ApiError 403 unless the Host header (when given) names a loopback address or localhost.
void check_loopback_host_header(const Request& r);
/// The value of cookie `name` in the Cookie header.
std::optional<std::string> cookie_value(const Request& r, const std::string& name);

} // namespace vsl::service
