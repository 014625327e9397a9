#include "service/http/api_error.hpp"

namespace vsl::service {

nlohmann::json problems_json(const std::vector<Problem>& problems) {
    nlohmann::json a = nlohmann::json::array();
    for (const Problem& p : problems) a.push_back({{"field", p.field}, {"message", p.message}});
    return a;
}

nlohmann::json error_json(const std::string& code, const std::string& message,
                          const std::vector<Problem>& problems) {
    return {
        {"error", {{"code", code}, {"message", message}, {"problems", problems_json(problems)}}}};
}

Response error_response(int status, const std::string& code, const std::string& message,
                        const std::vector<Problem>& problems) {
    return json_response(status, error_json(code, message, problems));
}

Response error_response(const ApiError& e) {
    return error_response(e.status(), e.code(), e.what(), e.problems());
}

std::string code_for_status(int status) {
    switch (status) {
    case 400:
        return "bad_request";
    case 401:
        return "unauthorized";
    case 403:
        return "forbidden";
    case 404:
        return "not_found";
    case 405:
        return "method_not_allowed";
    case 409:
        return "conflict";
    case 413:
        return "payload_too_large";
    case 414:
        return "uri_too_long";
    case 415:
        return "unsupported_media_type";
    case 416:
        return "range_not_satisfiable";
    case 422:
        return "unprocessable";
    case 500:
        return "internal";
    case 503:
        return "unavailable";
    default:
        return status >= 500 ? "internal" : "bad_request";
    }
}

} // namespace vsl::service
