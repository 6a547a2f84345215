#pragma once
// The one error type handlers throw: an HTTP status, a stable snake_case code
// and a message naming what was wrong. The router turns it into the JSON body
// {"error": {"code", "message"}} (plus the error's details, when it has
// any: e.g. the parameter, predicted figure and limit of an admission
// refusal); anything else thrown becomes a 500.
#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pmd {

class ApiError : public std::runtime_error {
public:
    ApiError(int status, std::string code, const std::string& message,
             std::vector<std::pair<std::string, std::string>> headers = {})
        : std::runtime_error(message), m_status(status), m_code(std::move(code)), m_headers(std::move(headers)) {}

    int status() const { return m_status; }
    const std::string& code() const { return m_code; }
    const std::vector<std::pair<std::string, std::string>>& headers() const { return m_headers; }
    // Fields added to the error object beside code and message.
    const nlohmann::json& details() const { return m_details; }
    ApiError& with_details(nlohmann::json details) {
        m_details = std::move(details);
        return *this;
    }

private:
    int m_status;
    std::string m_code;
    std::vector<std::pair<std::string, std::string>> m_headers;
    nlohmann::json m_details = nlohmann::json::object();
};

// The code the API uses for a status when nothing more specific applies.
std::string default_error_code(int status);

} // namespace pmd
