#pragma once
// The service's own request and response types. Handlers are plain functions from a Request to
// a Response, so they are tested without sockets; the HTTP library stays in http_server.cpp.
#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace vsl::service {

/// Header names are matched case-insensitively.
struct CaseInsensitiveLess {
    bool operator()(std::string_view a, std::string_view b) const;
};
using Headers = std::map<std::string, std::string, CaseInsensitiveLess>;

struct Request {
    std::string method = "GET"; ///< upper case
    std::string path = "/";     ///< without the query string
    std::map<std::string, std::string> query{};
    Headers headers{};
    std::string body{};
    std::string remote_addr{};
    std::string local_addr{}; ///< the server's end of the connection
    /// Filled by the router from "{name}" segments of the route's pattern.
    std::map<std::string, std::string> path_params{};

    std::optional<std::string> query_value(const std::string& key) const;
    std::optional<std::string> header(const std::string& name) const;
};

struct Response {
    int status = 200;
    std::string content_type = "application/json";
    std::string body{};
    Headers headers{};
};

/// A JSON response (the body is `j` dumped; NaN and infinities become null).
Response json_response(int status, const nlohmann::json& j);
Response text_response(int status, std::string content_type, std::string body);

/// Splits "a,b,,c" into {"a", "b", "c"} (empty items dropped, spaces trimmed).
std::vector<std::string> split_list(std::string_view text, char sep = ',');

} // namespace vsl::service
