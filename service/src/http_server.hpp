#pragma once
// The HTTP front end: the only part of photonmapd that knows cpp-httplib.
// It converts each request to an HttpRequest, hands it to the Router, and
// writes the HttpResponse back; it also serves static files and answers the
// library's own errors (413 for an oversized body, ...) with JSON.
//
// What it adds to cpp-httplib 0.11 (each a workaround in http_server.cpp):
// connections served by a ConnectionPool (head deadline, eviction, shutdown
// that does not wait for a slow client); the request framing checked before
// any body byte is read (Content-Length syntax and size, Transfer-Encoding,
// Content-Encoding, form/multipart types); the body read through httplib's
// content receiver, stopping at the limit (after decompression for gzip);
// Range ignored on API responses and limited to one range on static files;
// bearer-token authentication before the body; CORS; an escaped access log;
// a global budget of body bytes in flight, reserved before a body is read;
// header names checked as RFC 9112 tokens and one Transfer-Encoding at most;
// no SO_REUSEPORT (a second server on the port fails to bind).
#include "connection_pool.hpp"
#include "http_types.hpp"
#include "router.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace pmd {

struct HttpServerOptions {
    std::string host = "127.0.0.1";
    int port = 0;                        // 0: any free port
    int threads = 128;                   // connections served at once (ConnectionPool)
    std::size_t max_body_bytes = 0;      // 0: unlimited (after decompression)
    // Bytes of request bodies being read or handled at once, over all
    // connections: each body reserves its Content-Length (chunked or encoded
    // ones max_body_bytes) before any of it is read; past it, 503 at once.
    // 0: no global budget.
    std::size_t max_bodies_in_flight = 0;
    // The operator's bearer token: /metrics needs it (and /healthz shows its
    // details only with it). Empty: /metrics is open when `authenticate` is
    // not set, refused to every tenant token when it is.
    std::string metrics_token;
    double io_timeout_s = 120.0;         // socket read and write timeouts (each recv/send)
    double head_timeout_s = 10.0;        // request line + headers, whole
    int keep_alive_timeout_s = 5;
    std::vector<std::string> cors_origins; // Origin values allowed cross-origin; "*": any
    // Bearer token -> tenant; empty function: no authentication. Not asked
    // for /healthz, static files and CORS preflights.
    std::function<std::optional<std::string>(const std::string& token)> authenticate;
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
    ConnectionStats connection_stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace pmd
