#pragma once
// Routes (method, path pattern) to handlers, independent of the HTTP library.
// dispatch() never throws: every exception a handler lets out becomes a JSON
// error (ApiError -> its status; library errors -> 400/422; anything else,
// `catch (...)` included, -> 500), so no request can take the server down.
// A path that matches with another method answers 405 with Allow.
#include "http_types.hpp"
#include "metrics.hpp"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace pmd {

using Handler = std::function<HttpResponse(const HttpRequest&)>;

class Router {
public:
    explicit Router(Metrics* metrics = nullptr) : m_metrics(metrics) {}

    // `pattern` is a path with {name} segments, e.g. "/v1/scenes/{id}/frame";
    // each matches one non-empty path segment and lands in path_params.
    void add(const std::string& method, const std::string& pattern, Handler handler);
    HttpResponse dispatch(HttpRequest& request) const;

private:
    struct Route {
        std::string method, pattern;
        std::vector<std::string> segments; // "{name}" segments capture
        Handler handler;
        bool match(const std::vector<std::string>& path, std::map<std::string, std::string>& params) const;
    };
    HttpResponse run(const Route& route, const HttpRequest& request) const;

    Metrics* m_metrics;
    std::vector<Route> m_routes;
};

} // namespace pmd
