#include "http_server.hpp"
#include "api_error.hpp"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace pmd {

struct HttpServer::Impl {
    HttpServerOptions options;
    const Router& router;
    httplib::Server server;

    Impl(HttpServerOptions o, const Router& r) : options(std::move(o)), router(r) {}

    static HttpRequest convert(const httplib::Request& req) {
        HttpRequest r;
        r.method = req.method;
        r.path = req.path;
        for (const auto& [k, v] : req.params) r.query.emplace_back(k, v);
        for (const auto& [k, v] : req.headers) {
            std::string key = k;
            std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return char(std::tolower(c)); });
            r.headers.emplace(std::move(key), v);
        }
        r.body = req.body;
        return r;
    }

    void handle(const httplib::Request& req, httplib::Response& res) {
        HttpRequest request = convert(req);
        HttpResponse response = router.dispatch(request);
        res.status = response.status;
        for (auto& [k, v] : response.headers) res.set_header(k.c_str(), v);
        if (!response.content_type.empty()) res.set_header("Content-Type", response.content_type);
        res.body = std::move(response.body);
    }

    void configure() {
        const int threads = options.threads;
        server.new_task_queue = [threads] { return new httplib::ThreadPool(std::size_t(threads)); };
        if (options.max_body_bytes > 0) server.set_payload_max_length(options.max_body_bytes);
        const double io = options.io_timeout_s;
        const auto sec = time_t(io);
        const auto usec = time_t(std::lround((io - double(sec)) * 1e6));
        server.set_read_timeout(sec, usec);
        server.set_write_timeout(sec, usec);
        server.set_keep_alive_timeout(options.keep_alive_timeout_s);
        server.set_keep_alive_max_count(1000);
        server.set_tcp_nodelay(true);
        if (options.access_log)
            server.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
                options.access_log(req.method, req.path, res.status, res.body.size());
            });

        if (!options.web_dir.empty() && !server.set_mount_point("/", options.web_dir.string()))
            throw std::runtime_error("--web-dir " + options.web_dir.string() + ": not a directory");

        // Every method on every path goes to the router, which decides between
        // a handler, 404 and 405. Static files are tried first for GET/HEAD.
        auto h = [this](const httplib::Request& req, httplib::Response& res) { handle(req, res); };
        server.Get(".*", h);
        server.Post(".*", h);
        server.Put(".*", h);
        server.Patch(".*", h);
        server.Delete(".*", h);
        server.Options(".*", h);

        // Errors raised by httplib itself (413, 400 for a malformed request,
        // 404 for an unknown method) get the same JSON body as ours.
        server.set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request& req,
                                                                             httplib::Response& res) {
            if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
            std::string message = "HTTP " + std::to_string(res.status);
            if (res.status == 413) message = "request body exceeds the limit of " +
                                             std::to_string(options.max_body_bytes) + " bytes (--max-body-bytes)";
            else if (res.status == 404) message = "not found: " + req.path;
            const HttpResponse e = error_response(res.status, default_error_code(res.status), message);
            res.set_content(e.body, e.content_type.c_str());
            return httplib::Server::HandlerResponse::Handled;
        }));
        // The router catches everything; this is the last line of defence.
        server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
            const HttpResponse e = error_response(500, "internal", "internal error");
            res.status = 500;
            res.set_content(e.body, e.content_type.c_str());
        });
    }
};

HttpServer::HttpServer(HttpServerOptions options, const Router& router)
    : m_impl(std::make_unique<Impl>(std::move(options), router)) {
    m_impl->configure();
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::bind() {
    const HttpServerOptions& o = m_impl->options;
    int port = o.port;
    if (port == 0) port = m_impl->server.bind_to_any_port(o.host);
    else if (!m_impl->server.bind_to_port(o.host, port)) port = -1;
    if (port <= 0) throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(o.port));
    return port;
}

void HttpServer::serve() { m_impl->server.listen_after_bind(); }

void HttpServer::stop() {
    if (m_impl) m_impl->server.stop();
}

} // namespace pmd
