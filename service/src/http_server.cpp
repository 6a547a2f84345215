#include "http_server.hpp"
#include "api_error.hpp"
#include "log_text.hpp"
#include "query_params.hpp"

#include <httplib.h>

#include <malloc.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace {

// httplib 0.11 never shows a task the socket it serves: the listener calls
// accept() and enqueues a closure holding the descriptor. The one way to learn
// it is to see accept() return: this definition in the executable interposes
// the libc symbol that libcpp-httplib.so calls (ELF symbol resolution takes the
// executable's first), records the descriptor for the accepting thread, and
// the task queue's enqueue(), called right after on that same thread, takes
// it. Nothing else in photonmapd calls accept().
thread_local int t_accepted = -1;

} // namespace

extern "C" int accept(int fd, struct sockaddr* addr, socklen_t* len) {
    const int s = ::accept4(fd, addr, len, 0);
    t_accepted = s;
    return s;
}

// The same way, the recv() libcpp-httplib.so calls: httplib 0.11 reads a
// request line or header byte by byte into a string that grows until '\n'
// (a 1 GB line is 1 GB of memory), and Linux keeps delivering data after
// shutdown(SHUT_RD). The pool counts head bytes and can make reads end.
extern "C" ssize_t recv(int fd, void* buf, size_t n, int flags) {
    if (!pmd::ConnectionPool::may_read()) return 0;
    const ssize_t r = ::recvfrom(fd, buf, n, flags, nullptr, nullptr);
    if (r > 0 && !(flags & MSG_PEEK)) pmd::ConnectionPool::received(std::size_t(r));
    return r;
}

namespace pmd {

namespace {

// The pool behind httplib's TaskQueue interface.
class PoolQueue final : public httplib::TaskQueue {
public:
    explicit PoolQueue(std::shared_ptr<ConnectionPool> pool) : m_pool(std::move(pool)) {}
    void enqueue(std::function<void()> fn) override {
        const int fd = t_accepted >= 0 ? ::dup(t_accepted) : -1;
        t_accepted = -1;
        m_pool->submit(fd, std::move(fn));
    }
    void shutdown() override { m_pool->shutdown(); }

private:
    std::shared_ptr<ConnectionPool> m_pool;
};

// The tenant the current request's token named, for handle() on the same thread.
thread_local std::string t_tenant;

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool is_api_path(const std::string& path) {
    return path.rfind("/v1/", 0) == 0 || path == "/v1" || path == "/healthz" || path == "/metrics";
}

bool has_body_method(const std::string& m) { return m == "POST" || m == "PUT" || m == "PATCH" || m == "DELETE"; }

struct Refusal {
    int status;
    std::string code, message;
    std::vector<std::pair<std::string, std::string>> headers = {};
};

// Content-Length as sent: digits only (no sign, no spaces inside), at most 19.
std::optional<std::uint64_t> parse_length(const std::string& v) {
    if (v.empty() || v.size() > 19 || !std::all_of(v.begin(), v.end(), [](unsigned char c) { return std::isdigit(c); }))
        return std::nullopt;
    return std::stoull(v);
}

bool is_chunked(const httplib::Request& req) {
    return lower(req.get_header_value("Transfer-Encoding")) == "chunked";
}

// Checks what frames the body before any of it is read, so that a request the
// server will refuse is answered at once instead of after (or instead of
// never) receiving its body.
std::optional<Refusal> check_framing(const httplib::Request& req, std::size_t max_body) {
    if (!has_body_method(req.method)) return std::nullopt;
    const std::size_t n_length = req.get_header_value_count("Content-Length");
    if (req.has_header("Transfer-Encoding")) {
        if (!is_chunked(req))
            return Refusal{501, "not_implemented",
                           "Transfer-Encoding '" + req.get_header_value("Transfer-Encoding") +
                               "' is not supported (only chunked)"};
        if (n_length > 0)
            return Refusal{400, "bad_request", "both Transfer-Encoding and Content-Length given"};
    }
    if (n_length > 1) return Refusal{400, "bad_request", "Content-Length given more than once"};
    if (n_length == 1) {
        const std::string v = req.get_header_value("Content-Length");
        const auto n = parse_length(v);
        if (!n) return Refusal{400, "bad_request", "Content-Length '" + v.substr(0, 40) + "' is not a byte count"};
        if (max_body > 0 && *n > max_body)
            return Refusal{413, "payload_too_large",
                           "Content-Length " + v + " exceeds the limit of " + std::to_string(max_body) +
                               " bytes (--max-body-bytes)"};
    }
    if (req.has_header("Content-Encoding")) {
        const std::string enc = lower(req.get_header_value("Content-Encoding"));
        if (enc != "gzip" && enc != "deflate" && enc != "identity")
            return Refusal{415, "unsupported_media_type",
                           "Content-Encoding '" + enc + "' is not supported (gzip, deflate or none)"};
    }
    const std::string type = lower(req.get_header_value("Content-Type"));
    if (type.rfind("multipart/", 0) == 0 || type.rfind("application/x-www-form-urlencoded", 0) == 0)
        return Refusal{415, "unsupported_media_type",
                       "Content-Type '" + type.substr(0, 60) +
                           "': form uploads are not accepted; send the file as the body "
                           "(model/gltf-binary, model/gltf+json or application/json)"};
    return std::nullopt;
}

bool body_follows(const httplib::Request& req) {
    if (!has_body_method(req.method)) return false;
    if (is_chunked(req)) return true;
    const auto n = parse_length(req.get_header_value("Content-Length"));
    return n && *n > 0;
}

// The rest of the request body stays unread: the connection ends after this
// response, and the response says so.
void close_after(httplib::Response& res) {
    ConnectionPool::close_after_response();
    res.set_header("Connection", "close");
}

void write_error(httplib::Response& res, int status, const std::string& code, const std::string& message) {
    const HttpResponse e = error_response(status, code, message);
    res.status = status;
    res.set_content(e.body, e.content_type.c_str());
}

// Messages for the errors httplib raises itself (before our handlers run).
std::string library_error_message(const httplib::Request& req, int status) {
    switch (status) {
    case 400: return "malformed request: the request line or a header could not be parsed (each header line at most 8192 bytes)";
    case 404: return "not found: " + req.path;
    case 414: return "request line longer than 8192 bytes";
    case 416: return "Range header not satisfiable or malformed";
    case 413: return "request body too large";
    case 415: return "Content-Encoding not supported";
    default: return "HTTP " + std::to_string(status);
    }
}

std::string library_error_code(int status) {
    switch (status) {
    case 414: return "uri_too_long";
    case 416: return "range_not_satisfiable";
    default: return default_error_code(status);
    }
}

} // namespace

struct HttpServer::Impl {
    HttpServerOptions options;
    const Router& router;
    httplib::Server server;
    std::shared_ptr<ConnectionPool> pool;

    Impl(HttpServerOptions o, const Router& r) : options(std::move(o)), router(r) {}

    HttpRequest convert(const httplib::Request& req, std::string_view body) const {
        HttpRequest r;
        r.method = req.method;
        r.path = req.path;
        // From the raw target: httplib's parser drops repeated identical pairs,
        // which the API refuses like any repeated parameter.
        const auto q = req.target.find('?');
        if (q != std::string::npos) r.query = parse_query_string(std::string_view(req.target).substr(q + 1));
        for (const auto& [k, v] : req.headers) r.headers.emplace(lower(k), v);
        r.body = body;
        r.tenant = t_tenant;
        return r;
    }

    void handle(const httplib::Request& req, httplib::Response& res, std::string_view body) {
        ConnectionPool::body_done();
        HttpRequest request = convert(req, body);
        HttpResponse response = router.dispatch(request);
        res.status = response.status;
        for (auto& [k, v] : response.headers) res.set_header(k.c_str(), v);
        if (!response.content_type.empty()) res.set_header("Content-Type", response.content_type);
        res.body = std::move(response.body);
    }

    // POST/PUT/PATCH/DELETE: the body through httplib's content receiver,
    // refused as soon as it passes the limit (counted after decompression, so
    // a gzip bomb stops at the limit too).
    void handle_with_body(const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
        std::string body;
        if (body_follows(req)) {
            const std::size_t limit = options.max_body_bytes > 0 ? options.max_body_bytes : body.max_size();
            if (const auto n = parse_length(req.get_header_value("Content-Length")); n && !req.has_header("Content-Encoding"))
                body.reserve(std::size_t(*n));
            bool too_large = false;
            const bool ok = reader([&](const char* data, std::size_t n) {
                if (n > limit - body.size()) {
                    too_large = true;
                    return false;
                }
                // Grow geometrically but never past the limit: a chunked body
                // at the limit then costs at most 1.5x the limit while growing.
                if (body.size() + n > body.capacity())
                    body.reserve(std::min(limit, std::max({2 * body.capacity(), body.size() + n, std::size_t(1) << 20})));
                body.append(data, n);
                return true;
            });
            if (!ok) {
                close_after(res);
                std::string().swap(body);
                malloc_trim(0);
                if (too_large)
                    write_error(res, 413, "payload_too_large",
                                "request body exceeds the limit of " + std::to_string(limit) +
                                    " bytes (--max-body-bytes; counted after Content-Encoding is undone)");
                else
                    write_error(res, 400, "bad_request",
                                "request body incomplete or malformed (chunked framing, Content-Encoding, or the "
                                "connection ended early)");
                return;
            }
        }
        handle(req, res, body);
        if (body.capacity() >= (std::size_t(8) << 20)) {
            // glibc keeps a freed large body in its heap (its mmap threshold
            // grows to the largest block freed); give it back to the system.
            std::string().swap(body);
            malloc_trim(0);
        }
    }

    bool origin_allowed(const std::string& origin) const {
        for (const std::string& o : options.cors_origins)
            if (o == "*" || o == origin) return true;
        return false;
    }

    httplib::Server::HandlerResponse refuse(const httplib::Request& req, httplib::Response& res, const Refusal& r) {
        const_cast<httplib::Request&>(req).ranges.clear(); // an error is never sliced into ranges
        if (body_follows(req)) close_after(res);
        for (const auto& [k, v] : r.headers) res.set_header(k.c_str(), v);
        write_error(res, r.status, r.code, r.message);
        return httplib::Server::HandlerResponse::Handled;
    }

    // Runs when the request head is complete and before any body byte is read.
    httplib::Server::HandlerResponse pre_route(const httplib::Request& creq, httplib::Response& res) {
        ConnectionPool::request_started();
        t_tenant.clear();
        // httplib parsed Range into the (non-const) request it owns; only our
        // copy of it here is const.
        auto& req = const_cast<httplib::Request&>(creq);
        const bool api = is_api_path(req.path);
        if (api) {
            req.ranges.clear(); // API responses are whole: Range is ignored (RFC 9110 allows it)
            res.set_header("Accept-Ranges", "none");
        } else if (req.ranges.size() > 1) {
            return refuse(req, res, {416, "range_not_satisfiable",
                                     "only one byte range per request is served (got " +
                                         std::to_string(req.ranges.size()) + ")"});
        }

        const std::string origin = req.get_header_value("Origin");
        const bool cors = !origin.empty() && origin_allowed(origin);
        if (cors) {
            res.set_header("Access-Control-Allow-Origin", options.cors_origins == std::vector<std::string>{"*"} ? "*" : origin);
            res.set_header("Vary", "Origin");
            res.set_header("Access-Control-Expose-Headers",
                           "Location, Retry-After, Server-Timing, X-Photonmap-Cache, X-Photonmap-Scene, X-Photonmap-Layers");
        }
        if (req.method == "OPTIONS" && req.has_header("Access-Control-Request-Method")) {
            if (!cors) return refuse(req, res, {403, "forbidden", "cross-origin requests from '" + origin.substr(0, 100) +
                                                                      "' are not allowed (--cors-origin)"});
            res.status = 204;
            res.set_header("Access-Control-Allow-Methods", "GET, HEAD, POST, DELETE, OPTIONS");
            res.set_header("Access-Control-Allow-Headers", "Authorization, Content-Type");
            res.set_header("Access-Control-Max-Age", "600");
            return httplib::Server::HandlerResponse::Handled;
        }

        if (options.authenticate && api && req.path != "/healthz") {
            const std::string auth = req.get_header_value("Authorization");
            std::optional<std::string> tenant;
            if (auth.size() > 7 && lower(auth.substr(0, 7)) == "bearer ") tenant = options.authenticate(auth.substr(7));
            if (!tenant)
                return refuse(req, res, {401, "unauthorized",
                                         auth.empty() ? "this server needs a token: send Authorization: Bearer TOKEN"
                                                      : "the bearer token is not valid",
                                         {{"WWW-Authenticate", "Bearer realm=\"photonmapd\""}}});
            t_tenant = *tenant;
        }

        if (const auto r = check_framing(req, options.max_body_bytes)) return refuse(req, res, *r);
        return httplib::Server::HandlerResponse::Unhandled;
    }

    void configure() {
        ConnectionPoolOptions po;
        po.max_connections = std::size_t(std::max(1, options.threads));
        po.head_timeout_s = options.head_timeout_s;
        po.keep_alive_s = options.keep_alive_timeout_s;
        pool = std::make_shared<ConnectionPool>(po);
        auto shared = pool;
        server.new_task_queue = [shared] { return new PoolQueue(shared); };
        if (options.max_body_bytes > 0) server.set_payload_max_length(options.max_body_bytes);
        const double io = options.io_timeout_s;
        const auto sec = time_t(io);
        const auto usec = time_t(std::lround((io - double(sec)) * 1e6));
        server.set_read_timeout(sec, usec);
        server.set_write_timeout(sec, usec);
        server.set_keep_alive_timeout(options.keep_alive_timeout_s);
        server.set_keep_alive_max_count(1000);
        server.set_tcp_nodelay(true);
        server.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
            ConnectionPool::response_written();
            if (options.access_log)
                options.access_log(log_escape(req.method, 16), log_escape(req.path), res.status, res.body.size());
        });

        if (!options.web_dir.empty() && !server.set_mount_point("/", options.web_dir.string()))
            throw std::runtime_error("--web-dir " + options.web_dir.string() + ": not a directory");

        server.set_pre_routing_handler(
            [this](const httplib::Request& req, httplib::Response& res) { return pre_route(req, res); });
        // curl sends "Expect: 100-continue" before large bodies: answer the
        // refusal instead of inviting the body.
        server.set_expect_100_continue_handler([this](const httplib::Request& req, httplib::Response& res) {
            const auto r = check_framing(req, options.max_body_bytes);
            if (!r) return 100;
            close_after(res);
            write_error(res, r->status, r->code, r->message);
            return r->status;
        });

        // Every method on every path goes to the router, which decides between
        // a handler, 404 and 405. Static files are tried first for GET/HEAD.
        auto h = [this](const httplib::Request& req, httplib::Response& res) { handle(req, res, {}); };
        const httplib::Server::HandlerWithContentReader hb =
            [this](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
                handle_with_body(req, res, reader);
            };
        server.Get(".*", h);
        server.Post(".*", hb);
        server.Put(".*", hb);
        server.Patch(".*", hb);
        server.Delete(".*", hb);
        server.Options(".*", h);

        // Errors raised by httplib itself (400 for a malformed request, 414,
        // 416, 404 for an unknown method) get the same JSON body as ours.
        server.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request& req,
                                                                         httplib::Response& res) {
            if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
            const HttpResponse e =
                error_response(res.status, library_error_code(res.status), library_error_message(req, res.status));
            res.set_content(e.body, e.content_type.c_str());
            return httplib::Server::HandlerResponse::Handled;
        }));
        // The router catches everything; this is the last line of defence.
        server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
            write_error(res, 500, "internal", "internal error");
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

ConnectionStats HttpServer::connection_stats() const { return m_impl->pool->stats(); }

} // namespace pmd
