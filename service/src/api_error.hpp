#pragma once
// The one error type handlers throw: an HTTP status, a stable snake_case code
// and a message naming what was wrong. The router turns it into the JSON body
// {"error": {"code", "message"}}; anything else thrown becomes a 500.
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

private:
    int m_status;
    std::string m_code;
    std::vector<std::pair<std::string, std::string>> m_headers;
};

// The code the API uses for a status when nothing more specific applies.
std::string default_error_code(int status);

} // namespace pmd
