#pragma once
// The service's own view of an HTTP exchange, so that handlers, the router and
// their tests never see cpp-httplib types (only http_server.cpp does).
#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pmd {

// Query parameters in the order given; a key may repeat (and is then refused).
using QueryParams = std::vector<std::pair<std::string, std::string>>;

struct HttpRequest {
    std::string method;                            // upper case; HEAD is routed as GET
    std::string path;                              // decoded, without the query
    QueryParams query;
    std::map<std::string, std::string> headers;    // keys lower case
    std::string_view body;                         // valid for the duration of the handler
    std::map<std::string, std::string> path_params; // filled by the router: {id} -> value
    std::string tenant;                            // who the bearer token names ("" without --auth-tokens)
    bool operator_access = false;                  // the bearer token is the operator's (--metrics-token)

    // Header value or "" when absent; `name` in lower case.
    std::string header(const std::string& name) const {
        const auto it = headers.find(name);
        return it == headers.end() ? std::string() : it->second;
    }
    const std::string& param(const std::string& name) const { return path_params.at(name); }
};

// What a streamed body writes through (HttpResponse::stream).
struct StreamWriter {
    // Sends bytes at once (one chunk); false once the client is gone or too slow.
    std::function<bool(std::string_view)> write;
    // Whether the client has closed its side; never blocks, reads nothing.
    std::function<bool()> client_gone;
};

struct HttpResponse {
    int status = 200;
    std::string content_type;
    std::string body;
    std::vector<std::pair<std::string, std::string>> headers;
    // A body produced while it is sent (chunked transfer coding) instead of
    // `body`: called once, on the connection's own thread, after the status
    // and headers went out; it returns when the body is complete or the
    // client is gone. Destroyed unrun when the body is not wanted (HEAD).
    std::function<void(StreamWriter&)> stream;

    HttpResponse& header(std::string name, std::string value) {
        headers.emplace_back(std::move(name), std::move(value));
        return *this;
    }
};

// A JSON response; `json_text` is already serialised.
HttpResponse json_response(int status, std::string json_text);
// {"error": {"code", "message"}} with the given status.
HttpResponse error_response(int status, const std::string& code, const std::string& message,
                            const nlohmann::json& details = nlohmann::json::object());

} // namespace pmd
