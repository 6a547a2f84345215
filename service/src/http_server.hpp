#pragma once
// The HTTP front end: the only part of photonmapd that knows cpp-httplib.
// It converts each request to an HttpRequest, hands it to the Router, and
// writes the HttpResponse back; it also serves static files and answers the
// library's own errors (413 for an oversized body, ...) with JSON.
#include "http_types.hpp"
#include "router.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace pmd {

struct HttpServerOptions {
    std::string host = "127.0.0.1";
    int port = 0;                        // 0: any free port
    int threads = 32;
    std::size_t max_body_bytes = 0;      // 0: unlimited
    double io_timeout_s = 120.0;         // socket read and write timeouts
    int keep_alive_timeout_s = 5;
    std::filesystem::path web_dir;       // served at /, empty: none
    // Called after every response, errors of the HTTP layer included
    // (method, path, status, body bytes).
    std::function<void(const std::string&, const std::string&, int, std::size_t)> access_log;
};

class HttpServer {
public:
    HttpServer(HttpServerOptions options, const Router& router);
    ~HttpServer();
    HttpServer(const HttpServer&) = delete;
    HttpServer& operator=(const HttpServer&) = delete;

    // Binds the socket; returns the port. Throws std::runtime_error.
    int bind();
    // Serves until stop(); in-flight requests finish before it returns.
    void serve();
    // Stops accepting; safe from any thread.
    void stop();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace pmd
