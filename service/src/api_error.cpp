#include "api_error.hpp"
#include "http_types.hpp"

#include <nlohmann/json.hpp>

namespace pmd {

std::string default_error_code(int status) {
    switch (status) {
    case 400: return "bad_request";
    case 404: return "not_found";
    case 405: return "method_not_allowed";
    case 408: return "timeout";
    case 409: return "conflict";
    case 413: return "payload_too_large";
    case 415: return "unsupported_media_type";
    case 422: return "invalid_scene";
    case 429: return "queue_full";
    case 503: return "not_ready";
    default: return status >= 500 ? "internal" : "bad_request";
    }
}

HttpResponse json_response(int status, std::string json_text) {
    HttpResponse r;
    r.status = status;
    r.content_type = "application/json";
    r.body = std::move(json_text);
    return r;
}

HttpResponse error_response(int status, const std::string& code, const std::string& message,
                            const nlohmann::json& details) {
    nlohmann::json body = {{"error", {{"code", code}, {"message", message}}}};
    if (details.is_object())
        for (const auto& [key, value] : details.items())
            if (key != "code" && key != "message") body["error"][key] = value;
    // Replace invalid UTF-8 (an echoed bad parameter) instead of throwing.
    return json_response(status, body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

} // namespace pmd
