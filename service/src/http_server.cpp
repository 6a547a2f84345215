#include "http_server.hpp"
#include "api_error.hpp"
#include "log_text.hpp"
#include "query_params.hpp"

#include <httplib.h>

#include <malloc.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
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
//
// It also never reads past the request being parsed. httplib 0.11 makes a
// new stream (with an empty read buffer) for each request of a connection, so
// whatever its 4 KiB reads took beyond the request was lost: of pipelined
// requests only the first was answered. So the head is read up to its blank
// line and no further (a peek finds it), and a body with a Content-Length no
// further than its length; the next request stays in the socket.
namespace {

// unbounded: not a connection thread, or between a head and its routing (no
// read happens there), or a chunked body (whose end only httplib's parser sees).
enum class ReadPhase { unbounded, head, body };

struct ReadState {
    bool connection = false; // a connection of the pool is served on this thread
    ReadPhase phase = ReadPhase::unbounded;
    int newline = 0;           // head: 1 after '\n', 2 after "\n\r" (a blank line ends the head)
    std::uint64_t body_left = 0;
};

thread_local ReadState t_read;

// Bytes of buf[0, n) up to and including the end of the head, or n.
std::size_t head_end(const char* buf, std::size_t n, int& newline, bool& ended) {
    for (std::size_t i = 0; i < n; ++i) {
        const char c = buf[i];
        if (c == '\n') {
            if (newline >= 1) {
                ended = true;
                newline = 0;
                return i + 1;
            }
            newline = 1;
        } else if (c == '\r' && newline == 1) {
            newline = 2;
        } else if (c != '\r') {
            newline = 0;
        }
    }
    return n;
}

} // namespace

extern "C" ssize_t recv(int fd, void* buf, size_t n, int flags) {
    if (!pmd::ConnectionPool::may_read()) return 0;
    ReadState& st = t_read;
    if ((flags & MSG_PEEK) || st.phase == ReadPhase::unbounded) {
        const ssize_t r = ::recvfrom(fd, buf, n, flags, nullptr, nullptr);
        if (r > 0 && !(flags & MSG_PEEK)) pmd::ConnectionPool::received(std::size_t(r));
        return r;
    }
    if (st.phase == ReadPhase::body) {
        if (st.body_left == 0) return 0; // httplib asks for no more than the length; never past it
        n = std::size_t(std::min<std::uint64_t>(n, st.body_left));
        const ssize_t r = ::recvfrom(fd, buf, n, flags, nullptr, nullptr);
        if (r > 0) {
            st.body_left -= std::uint64_t(r);
            if (st.body_left == 0) st.phase = ReadPhase::head;
        }
        return r;
    }
    // The head: peek, then take up to the blank line that ends it.
    const ssize_t peeked = ::recvfrom(fd, buf, n, flags | MSG_PEEK, nullptr, nullptr);
    if (peeked <= 0) return peeked;
    int newline = st.newline;
    bool ended = false;
    const std::size_t take = head_end(static_cast<const char*>(buf), std::size_t(peeked), newline, ended);
    const ssize_t r = ::recvfrom(fd, buf, take, flags, nullptr, nullptr);
    if (r > 0) {
        pmd::ConnectionPool::received(std::size_t(r));
        if (std::size_t(r) == take) {
            st.newline = newline;
            if (ended) st.phase = ReadPhase::unbounded; // pre_route sets the body's length
        }
    }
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
        m_pool->submit(fd, [fn = std::move(fn)] {
            t_read = ReadState{true, ReadPhase::head};
            fn();
            t_read = ReadState{};
        });
    }
    void shutdown() override { m_pool->shutdown(); }

private:
    std::shared_ptr<ConnectionPool> m_pool;
};

// The tenant the current request's token named, for handle() on the same thread.
thread_local std::string t_tenant;
thread_local bool t_operator = false;
// Body bytes this thread's request reserved of the global in-flight budget.
thread_local std::size_t t_body_reserved = 0;

// Equal strings, compared in time that depends on their lengths only.
bool same_secret(const std::string& a, const std::string& b) {
    unsigned char diff = a.size() == b.size() ? 0 : 1;
    const std::size_t n = std::max(a.size(), b.size());
    for (std::size_t i = 0; i < n; ++i)
        diff |= static_cast<unsigned char>((i < a.size() ? a[i] : 0) ^ (i < b.size() ? b[i] : 0));
    return diff == 0;
}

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

// RFC 9112: a field name is a token (no whitespace before the colon), and a
// request whose framing could be read two ways is answered 400 and the
// connection closed. "Transfer-Encoding : chunked" would otherwise be an
// unknown header to us and chunked to a proxy in front; of two
// Transfer-Encoding headers, which one counts is anyone's guess.
std::optional<Refusal> check_header_names(const httplib::Request& req) {
    for (const auto& [name, value] : req.headers) {
        const bool token = !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
            return c > 0x20 && c < 0x7f && c != ':' && c != '"' && c != '(' && c != ')' && c != ',' && c != '/' &&
                   c != ';' && c != '<' && c != '=' && c != '>' && c != '?' && c != '@' && c != '[' &&
                   c != '\\' && c != ']' && c != '{' && c != '}';
        });
        if (!token)
            return Refusal{400, "bad_request",
                           "malformed header name '" + name.substr(0, 60) +
                               "' (no whitespace is allowed between a header's name and its colon)"};
    }
    if (req.get_header_value_count("Transfer-Encoding") > 1)
        return Refusal{400, "bad_request", "Transfer-Encoding given more than once"};
    return std::nullopt;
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

// The reads of the body (recv above): up to its Content-Length, then the next
// head. A chunked body's end is known only to httplib's parser: reads are not
// bounded and the connection closes after the response (a request pipelined
// behind it would be lost otherwise).
void frame_reads(const httplib::Request& req) {
    ReadState& st = t_read;
    if (!st.connection) return;
    st.newline = 0;
    const auto n = parse_length(req.get_header_value("Content-Length"));
    if (req.has_header("Transfer-Encoding")) {
        st.phase = ReadPhase::unbounded;
        ConnectionPool::close_after_response();
    } else if (n && *n > 0 && has_body_method(req.method)) {
        st.phase = ReadPhase::body;
        st.body_left = *n;
    } else {
        st.phase = ReadPhase::head;
    }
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
    std::atomic<std::size_t> bodies_in_flight{0};

    // Reserves `n` body bytes of the global budget for this thread's request.
    bool reserve_body(std::size_t n) {
        std::size_t cur = bodies_in_flight.load();
        do {
            if (n > options.max_bodies_in_flight - std::min(cur, options.max_bodies_in_flight)) return false;
        } while (!bodies_in_flight.compare_exchange_weak(cur, cur + n));
        t_body_reserved = n;
        return true;
    }
    void release_body() {
        if (t_body_reserved == 0) return;
        bodies_in_flight.fetch_sub(t_body_reserved);
        t_body_reserved = 0;
    }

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
        r.operator_access = t_operator;
        return r;
    }

    void handle(const httplib::Request& req, httplib::Response& res, std::string_view body) {
        ConnectionPool::body_done();
        HttpRequest request = convert(req, body);
        HttpResponse response = router.dispatch(request);
        res.status = response.status;
        for (auto& [k, v] : response.headers) res.set_header(k.c_str(), v);
        if (response.stream) {
            // The provider runs on this connection's thread once the headers
            // are written; httplib frames each write as one chunk.
            res.set_chunked_content_provider(
                response.content_type,
                [stream = std::move(response.stream)](std::size_t, httplib::DataSink& sink) {
                    StreamWriter w;
                    w.write = [&sink](std::string_view s) { return sink.write(s.data(), s.size()); };
                    w.client_gone = [] { return ConnectionPool::peer_gone(); };
                    try {
                        stream(w);
                    } catch (...) {
                        return false; // the connection is closed without the last chunk
                    }
                    sink.done();
                    return true;
                });
            return;
        }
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
                release_body();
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
        std::string().swap(body);
        release_body();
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
        release_body(); // a reservation a request before left (it never reached its handler)
        frame_reads(creq);
        if (creq.has_header("Transfer-Encoding")) close_after(res);
        t_tenant.clear();
        t_operator = false;
        if (const auto r = check_header_names(creq)) {
            close_after(res); // whatever follows cannot be framed with certainty
            return refuse(creq, res, *r);
        }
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

        const std::string auth = req.get_header_value("Authorization");
        const std::string bearer = auth.size() > 7 && lower(auth.substr(0, 7)) == "bearer " ? auth.substr(7) : "";
        // On a server without tokens of any kind everyone is the operator
        // (as everyone may delete every scene there).
        t_operator = (!options.metrics_token.empty() && !bearer.empty() && same_secret(bearer, options.metrics_token)) ||
                     (options.metrics_token.empty() && !options.authenticate);
        if (req.path == "/metrics" && !t_operator) {
            // Global counters are the operator's: open only on a server
            // without tokens of any kind.
            if (!options.metrics_token.empty() || options.authenticate) {
                if (bearer.empty())
                    return refuse(req, res, {401, "unauthorized", "/metrics needs the operator's token (--metrics-token)",
                                             {{"WWW-Authenticate", "Bearer realm=\"photonmapd\""}}});
                return refuse(req, res, {403, "forbidden",
                                         "/metrics needs the operator's token (--metrics-token); a tenant's token "
                                         "does not read it"});
            }
        } else if (options.authenticate && api && req.path != "/healthz" && req.path != "/metrics") {
            std::optional<std::string> tenant;
            if (!bearer.empty()) tenant = options.authenticate(bearer);
            if (!tenant)
                return refuse(req, res, {401, "unauthorized",
                                         auth.empty() ? "this server needs a token: send Authorization: Bearer TOKEN"
                                                      : "the bearer token is not valid",
                                         {{"WWW-Authenticate", "Bearer realm=\"photonmapd\""}}});
            t_tenant = *tenant;
        }

        if (const auto r = check_framing(req, options.max_body_bytes)) return refuse(req, res, *r);
        // The body's bytes are reserved before any is read: when the budget
        // is spent, the answer comes at once, not after the body.
        if (options.max_bodies_in_flight > 0 && body_follows(req)) {
            std::size_t need = options.max_body_bytes > 0 ? options.max_body_bytes : options.max_bodies_in_flight;
            if (const auto n = parse_length(req.get_header_value("Content-Length"));
                n && !req.has_header("Content-Encoding"))
                need = std::size_t(std::min<std::uint64_t>(*n, need));
            if (!reserve_body(need))
                return refuse(req, res, {503, "busy",
                                         "the server is reading as many request bodies as it may at once "
                                         "(--max-body-bytes-in-flight); retry later",
                                         {{"Retry-After", "1"}}});
        }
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
        // httplib's default sets SO_REUSEPORT, with which a second server on
        // the same port binds too and the kernel splits the connections
        // between them. SO_REUSEADDR alone: restarts still bind at once.
        server.set_socket_options([](int sock) {
            int yes = 1;
            ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
        });
        server.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
            ConnectionPool::response_written();
            release_body();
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
    errno = 0;
    if (port == 0) port = m_impl->server.bind_to_any_port(o.host);
    else if (!m_impl->server.bind_to_port(o.host, port)) port = -1;
    const int err = errno;
    if (port <= 0)
        throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(o.port) +
                                 (err ? std::string(": ") + std::strerror(err) : std::string()));
    return port;
}

void HttpServer::serve() { m_impl->server.listen_after_bind(); }

void HttpServer::stop() {
    if (m_impl) m_impl->server.stop();
}

ConnectionStats HttpServer::connection_stats() const { return m_impl->pool->stats(); }

} // namespace pmd
