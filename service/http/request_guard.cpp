#include "service/http/request_guard.hpp"

#include "service/http/api_error.hpp"
#include "service/http/auth.hpp"

#include <algorithm>
#include <cctype>

namespace vsl::service {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t");
    if (a == std::string::npos) return {};
    return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

/// "host:port" without the port ("[::1]:8080" -> "::1").
std::string host_part(const std::string& host_port) {
    if (!host_port.empty() && host_port.front() == '[') {
        const auto close = host_port.find(']');
        return close == std::string::npos ? host_port : host_port.substr(1, close - 1);
    }
    return host_port.substr(0, host_port.find(':'));
}

} // namespace

void check_content_type(const Request& r, const std::string& media_type) {
    const std::string given = r.header("Content-Type").value_or("");
    if (lower(trim(given.substr(0, given.find(';')))) == media_type) return;
    throw ApiError(
        415, "unsupported_media_type",
        "this route takes 'Content-Type: " + media_type + "'" +
            (given.empty() ? " (none was given)" : " (not '" + given.substr(0, 60) + "')"),
        {{"Content-Type", "must be " + media_type}});
}

void check_same_origin(const Request& r) {
    if (lower(r.header("Sec-Fetch-Site").value_or("")) == "cross-site")
        throw ApiError(403, "forbidden_origin",
                       "a page of another site may not write to this service");
    const auto origin = r.header("Origin");
    if (!origin) return; // not a browser, or a same-origin GET-like request
    const std::string host = lower(r.header("Host").value_or(""));
    const std::string o = lower(*origin);
    if (!host.empty() && (o == "http://" + host || o == "https://" + host)) return;
    throw ApiError(403, "forbidden_origin",
                   "a page of another origin (" + origin->substr(0, 80) +
                       ") may not write to this service",
                   {{"Origin", "must be this service's own origin"}});
}

void check_loopback_host_header(const Request& r) {
    const auto host = r.header("Host");
    if (!host) return;
    const std::string name = lower(host_part(*host));
    // Numeric addresses and localhost only: resolving a name here would let a DNS-rebound
    // name (evil.example -> 127.0.0.1) pass.
    if (name == "localhost" || name == "::1" || is_loopback_address(name)) return;
    throw ApiError(403, "forbidden_host",
                   "this service is on loopback and answers only requests for a loopback "
                   "address or localhost (Host '" +
                       host->substr(0, 80) + "')",
                   {{"Host", "must be 127.0.0.1, [::1] or localhost"}});
}

std::optional<std::string> cookie_value(const Request& r, const std::string& name) {
    const std::string all = r.header("Cookie").value_or("");
    std::size_t pos = 0;
    while (pos < all.size()) {
        const std::size_t end = std::min(all.find(';', pos), all.size());
        const std::string item = trim(all.substr(pos, end - pos));
        const auto eq = item.find('=');
        if (eq != std::string::npos && item.substr(0, eq) == name) return item.substr(eq + 1);
        pos = end + 1;
    }
    return std::nullopt;
}

} // namespace vsl::service
