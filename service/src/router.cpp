#include "router.hpp"
#include "api_error.hpp"
#include "log_text.hpp"
#include "query_params.hpp"
#include "scene_store.hpp"

#include <photonmap/error.hpp>

#include <chrono>
#include <cstdio>

namespace pmd {

namespace {

// "/a/b/" -> {"a", "b", ""}: a trailing slash is a segment of its own, so
// "/v1/scenes/" does not match "/v1/scenes".
std::vector<std::string> split_path(const std::string& path) {
    std::vector<std::string> out;
    std::size_t start = path.empty() || path[0] != '/' ? 0 : 1;
    for (;;) {
        const std::size_t slash = path.find('/', start);
        out.push_back(path.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
        if (slash == std::string::npos) return out;
        start = slash + 1;
    }
}

bool is_capture(const std::string& segment) {
    return segment.size() > 2 && segment.front() == '{' && segment.back() == '}';
}

} // namespace

bool Router::Route::match(const std::vector<std::string>& path, std::map<std::string, std::string>& params) const {
    if (path.size() != segments.size()) return false;
    for (std::size_t i = 0; i < path.size(); ++i) {
        if (is_capture(segments[i])) {
            if (path[i].empty()) return false;
        } else if (segments[i] != path[i]) {
            return false;
        }
    }
    params.clear();
    for (std::size_t i = 0; i < path.size(); ++i)
        if (is_capture(segments[i])) params[segments[i].substr(1, segments[i].size() - 2)] = path[i];
    return true;
}

void Router::add(const std::string& method, const std::string& pattern, Handler handler) {
    m_routes.push_back({method, pattern, split_path(pattern), std::move(handler)});
}

HttpResponse Router::run(const Route& route, const HttpRequest& request) const {
    try {
        return route.handler(request);
    } catch (const ApiError& e) {
        HttpResponse r = error_response(e.status(), e.code(), e.what(), e.details());
        for (const auto& h : e.headers()) r.headers.push_back(h);
        return r;
    } catch (const StoreUnavailable& e) {
        // A read-only or full data directory: the server's fault, not the request's.
        return error_response(507, "insufficient_storage", e.what());
    } catch (const QueryError& e) {
        return error_response(400, "bad_request", e.what());
    } catch (const pm::SceneError& e) {
        return error_response(422, "invalid_scene", e.what());
    } catch (const pm::SettingsError& e) {
        return error_response(400, "bad_request", e.what());
    } catch (const std::bad_alloc&) {
        return error_response(503, "out_of_memory", "out of memory; try a smaller request");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "photonmapd: %s %s: internal error: %s\n", log_escape(request.method, 16).c_str(),
                     log_escape(request.path).c_str(), log_escape(e.what()).c_str());
        return error_response(500, "internal", std::string("internal error: ") + e.what());
    } catch (...) {
        std::fprintf(stderr, "photonmapd: %s %s: unknown internal error\n", log_escape(request.method, 16).c_str(),
                     log_escape(request.path).c_str());
        return error_response(500, "internal", "internal error");
    }
}

HttpResponse Router::dispatch(HttpRequest& request) const {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string method = request.method == "HEAD" ? "GET" : request.method;
    std::string allowed;
    const Route* found = nullptr;
    const std::vector<std::string> path = split_path(request.path);
    std::map<std::string, std::string> params;
    for (const Route& route : m_routes) {
        if (!route.match(path, params)) continue;
        if (route.method != method) {
            if (allowed.find(route.method) == std::string::npos) allowed += (allowed.empty() ? "" : ", ") + route.method;
            continue;
        }
        found = &route;
        request.path_params = params;
        break;
    }

    HttpResponse response;
    std::string endpoint;
    if (found) {
        endpoint = found->method + " " + found->pattern;
        response = run(*found, request);
    } else if (!allowed.empty()) {
        endpoint = "method_not_allowed";
        response = error_response(405, "method_not_allowed",
                                  request.method + " is not allowed on " + request.path + " (allowed: " + allowed + ")");
        response.header("Allow", allowed);
    } else {
        endpoint = "not_found";
        response = error_response(404, "not_found", "no route for " + request.path);
    }
    if (m_metrics)
        m_metrics->observe_request(endpoint, response.status,
                                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return response;
}

} // namespace pmd
