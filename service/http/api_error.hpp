#pragma once
// The one error shape of the API:
//   {"error": {"code": "not_found", "message": "...", "problems": [{"field": ..., "message":
//   ...}]}}
// Handlers throw ApiError; the router turns it (and any other exception, as a 500) into that.
#include "jobs/spec_reader.hpp"
#include "service/http/http.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace vsl::service {

using Problem = jobs::Problem;

class ApiError : public std::runtime_error {
  public:
    ApiError(int status, std::string code, std::string message, std::vector<Problem> problems = {})
        : std::runtime_error(message), status_(status), code_(std::move(code)),
          problems_(std::move(problems)) {}

    int status() const noexcept { return status_; }
    const std::string& code() const noexcept { return code_; }
    const std::vector<Problem>& problems() const noexcept { return problems_; }

    static ApiError bad_request(std::string message, std::vector<Problem> problems = {}) {
        return ApiError(400, "bad_request", std::move(message), std::move(problems));
    }
    /// A 400 naming one field.
    static ApiError bad_field(const std::string& field, const std::string& message) {
        return bad_request(field + ": " + message, {{field, message}});
    }
    static ApiError not_found(std::string message) {
        return ApiError(404, "not_found", std::move(message));
    }
    static ApiError conflict(std::string message) {
        return ApiError(409, "conflict", std::move(message));
    }

  private:
    int status_;
    std::string code_;
    std::vector<Problem> problems_;
};

nlohmann::json problems_json(const std::vector<Problem>& problems);
/// The error document.
nlohmann::json error_json(const std::string& code, const std::string& message,
                          const std::vector<Problem>& problems = {});
Response error_response(int status, const std::string& code, const std::string& message,
                        const std::vector<Problem>& problems = {});
Response error_response(const ApiError& e);
/// The code used for a bare HTTP status (404 -> "not_found", 413 -> "payload_too_large" ...).
std::string code_for_status(int status);

} // namespace vsl::service
