#pragma once
// The threads that serve HTTP connections, and the watchdog that keeps slow
// clients from pinning them. cpp-httplib 0.11 (Debian) serves each accepted
// socket on a task of its TaskQueue and bounds a request's head only by the
// per-recv read timeout, so a client trickling one header byte every few
// seconds holds a thread forever, and SIGTERM waits for it. This pool:
//  - runs one connection per thread, growing on demand up to max_connections;
//  - gives every connection a deadline for its request head (from accept, or
//    from the end of the previous response plus the keep-alive wait); the
//    watchdog shuts the socket down when it passes, so the blocked recv ends;
//  - when all threads are busy, evicts the connection that has waited longest
//    for its head (a slow or idle client) to make room for the new one;
//  - at shutdown closes the reading side of every connection still reading a
//    head or a body (those end at once); requests being answered still write
//    their response, and their connection closes after it.
// The socket of each connection is a dup() the pool owns, so shutting it down
// can never hit a descriptor number the library has closed and reused.
// No httplib types here: http_server.cpp adapts it to httplib::TaskQueue.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace pmd {

struct ConnectionPoolOptions {
    std::size_t max_connections = 128; // threads; one per connection being served
    double head_timeout_s = 10.0;      // longest a request line + headers may take
    double keep_alive_s = 5.0;         // idle wait between requests (httplib closes after it)
    double linger_s = 1.0;             // draining an unread body before closing
    std::size_t max_head_bytes = 64 << 10; // request line + headers (httplib 0.11 grows a line without '\n' unbounded)
};

struct ConnectionStats {
    std::size_t open = 0;          // connections accepted and not yet closed
    std::size_t busy = 0;          // in a handler (head complete)
    std::size_t head_timeouts = 0; // closed by the watchdog
    std::size_t evictions = 0;     // closed to make room when every thread was busy
    std::size_t head_overflows = 0; // closed for a head longer than max_head_bytes
};

class ConnectionPool {
public:
    explicit ConnectionPool(ConnectionPoolOptions options);
    ~ConnectionPool(); // shutdown()
    ConnectionPool(const ConnectionPool&) = delete;
    ConnectionPool& operator=(const ConnectionPool&) = delete;

    // Serves `serve` (which reads, answers and closes the connection) on a
    // pool thread. `fd` is a descriptor of the connection's socket that the
    // pool owns and closes (-1: unknown, no deadline can be enforced).
    void submit(int fd, std::function<void()> serve);
    // Shuts down the reading side of every connection and joins the threads.
    void shutdown();
    ConnectionStats stats() const;

    // Called on a connection's own thread by the HTTP layer:
    // the request head is complete (no head deadline while it is answered)
    static void request_started();
    // the body (if any) has been read; the request is being answered
    static void body_done();
    // the response was written; the next request's head has a deadline again
    static void response_written();
    // the request body was left unread: close after this response (lingering)
    static void close_after_response();
    // The client has closed the connection (or the pool shut it down) while
    // its response is being written: a poll of the socket, reading nothing.
    // For long responses, to stop producing what nobody will read.
    static bool peer_gone();

    // For the recv() the HTTP layer sees (http_server.cpp interposes it):
    // false when the connection must read no more (it is closing, or its head
    // passed max_head_bytes): recv then reports end of stream.
    static bool may_read();
    // Counts bytes received; a head past max_head_bytes stops further reads.
    static void received(std::size_t n);

    struct Connection; // one accepted socket (public only for the thread-local pointer to it)

private:
    using ConnPtr = std::shared_ptr<Connection>;
    using Clock = std::chrono::steady_clock;

    void worker();
    void watchdog();
    void evict_one_locked();
    void finish_response(Connection& c);

    ConnectionPoolOptions m_options;
    mutable std::mutex m_mutex;
    std::condition_variable m_work_cv, m_watch_cv;
    std::deque<std::pair<ConnPtr, std::function<void()>>> m_jobs;
    std::list<ConnPtr> m_open; // accepted, not closed; oldest first
    std::vector<std::thread> m_threads;
    std::size_t m_idle = 0;
    bool m_stopping = false;
    std::size_t m_head_timeouts = 0, m_evictions = 0, m_head_overflows = 0;
    std::thread m_watchdog;
};

} // namespace pmd
