#include "connection_pool.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>

namespace pmd {

struct ConnectionPool::Connection {
    int fd = -1;
    ConnectionPool* pool = nullptr;
    // Guarded by the pool's mutex.
    bool in_handler = false;
    bool answering = false;    // in_handler and the body read: shutdown lets it write its response
    bool killed = false;       // shut down by the watchdog, an eviction or shutdown
    bool close_after = false;
    std::size_t head_bytes = 0; // received since the last head began
    std::atomic<bool> refuse_reads{false};
    Clock::time_point deadline; // for the head, while !in_handler
    std::list<ConnPtr>::iterator it;
};

namespace {

thread_local ConnectionPool::Connection* t_connection = nullptr;

std::chrono::nanoseconds seconds(double s) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

} // namespace

ConnectionPool::ConnectionPool(ConnectionPoolOptions options) : m_options(options) {
    if (m_options.max_connections < 1) m_options.max_connections = 1;
    m_watchdog = std::thread([this] { watchdog(); });
}

ConnectionPool::~ConnectionPool() { shutdown(); }

void ConnectionPool::submit(int fd, std::function<void()> serve) {
    auto c = std::make_shared<Connection>();
    c->fd = fd;
    c->pool = this;
    c->deadline = Clock::now() + seconds(m_options.head_timeout_s);
    std::unique_lock lock(m_mutex);
    if (m_stopping) {
        if (fd >= 0) ::shutdown(fd, SHUT_RDWR);
        c->killed = true;
    }
    c->it = m_open.insert(m_open.end(), c);
    if (m_open.size() > m_options.max_connections) evict_one_locked();
    m_jobs.emplace_back(std::move(c), std::move(serve));
    // Idle threads may not have woken for earlier jobs yet: count them against the queue.
    if (m_jobs.size() > m_idle && m_threads.size() < m_options.max_connections && !m_stopping)
        m_threads.emplace_back([this] { worker(); });
    lock.unlock();
    m_work_cv.notify_one();
}

// The connection that has waited longest for a request head goes; requests
// being answered are never cut.
void ConnectionPool::evict_one_locked() {
    for (const ConnPtr& c : m_open) {
        if (c->in_handler || c->killed || c->fd < 0) continue;
        ::shutdown(c->fd, SHUT_RDWR);
        c->killed = true;
        c->refuse_reads = true;
        ++m_evictions;
        return;
    }
}

void ConnectionPool::worker() {
    std::unique_lock lock(m_mutex);
    for (;;) {
        ++m_idle;
        m_work_cv.wait(lock, [&] { return m_stopping || !m_jobs.empty(); });
        --m_idle;
        if (m_jobs.empty()) return; // stopping and drained
        auto [c, serve] = std::move(m_jobs.front());
        m_jobs.pop_front();
        lock.unlock();
        t_connection = c.get();
        try {
            serve(); // httplib reads, answers and closes its own descriptor
        } catch (...) {
        }
        t_connection = nullptr;
        lock.lock();
        m_open.erase(c->it);
        if (c->fd >= 0) ::close(c->fd);
        c->fd = -1;
    }
}

void ConnectionPool::watchdog() {
    std::unique_lock lock(m_mutex);
    while (!m_stopping) {
        m_watch_cv.wait_for(lock, std::chrono::milliseconds(200));
        const auto now = Clock::now();
        for (const ConnPtr& c : m_open) {
            if (c->in_handler || c->killed || c->fd < 0 || now < c->deadline) continue;
            ::shutdown(c->fd, SHUT_RDWR);
            c->killed = true;
            c->refuse_reads = true;
            ++m_head_timeouts;
        }
    }
}

void ConnectionPool::shutdown() {
    {
        std::lock_guard lock(m_mutex);
        if (m_stopping && m_threads.empty() && !m_watchdog.joinable()) return;
        m_stopping = true;
        // Heads being read end now; a request being answered still writes its
        // response (the writing side stays open) and then the connection closes.
        // (Shutting the reading side of a connection being answered would make
        // httplib's write refuse: it checks the socket with a peek first.)
        for (const ConnPtr& c : m_open)
            if (c->fd >= 0 && !c->answering) {
                ::shutdown(c->fd, SHUT_RD);
                c->refuse_reads = true;
            }
    }
    m_work_cv.notify_all();
    m_watch_cv.notify_all();
    for (std::thread& t : m_threads)
        if (t.joinable()) t.join();
    m_threads.clear();
    if (m_watchdog.joinable()) m_watchdog.join();
}

ConnectionStats ConnectionPool::stats() const {
    std::lock_guard lock(m_mutex);
    ConnectionStats s;
    s.open = m_open.size();
    s.busy = std::size_t(std::count_if(m_open.begin(), m_open.end(), [](const ConnPtr& c) { return c->in_handler; }));
    s.head_timeouts = m_head_timeouts;
    s.evictions = m_evictions;
    s.head_overflows = m_head_overflows;
    return s;
}

void ConnectionPool::request_started() {
    Connection* c = t_connection;
    if (!c) return;
    std::lock_guard lock(c->pool->m_mutex);
    c->in_handler = true;
    c->answering = false;
}

bool ConnectionPool::may_read() {
    const Connection* c = t_connection;
    return !c || !c->refuse_reads.load(std::memory_order_relaxed);
}

void ConnectionPool::received(std::size_t n) {
    Connection* c = t_connection;
    if (!c) return;
    std::lock_guard lock(c->pool->m_mutex);
    if (c->in_handler) return;
    c->head_bytes += n;
    if (c->head_bytes > c->pool->m_options.max_head_bytes && !c->refuse_reads) {
        c->refuse_reads = true;
        ++c->pool->m_head_overflows;
    }
}

void ConnectionPool::body_done() {
    Connection* c = t_connection;
    if (!c) return;
    std::lock_guard lock(c->pool->m_mutex);
    c->answering = true;
}

void ConnectionPool::close_after_response() {
    Connection* c = t_connection;
    if (!c) return;
    std::lock_guard lock(c->pool->m_mutex);
    c->close_after = true;
}

bool ConnectionPool::peer_gone() {
    const Connection* c = t_connection;
    if (!c || c->fd < 0) return false;
    pollfd p{c->fd, POLLIN | POLLRDHUP, 0};
    if (::poll(&p, 1, 0) <= 0) return false;
    if (p.revents & (POLLRDHUP | POLLHUP | POLLERR | POLLNVAL)) return true;
    // Bytes waiting are a request pipelined behind this one: still there.
    char b = 0;
    return (p.revents & POLLIN) && ::recvfrom(c->fd, &b, 1, MSG_PEEK | MSG_DONTWAIT, nullptr, nullptr) == 0;
}

void ConnectionPool::response_written() {
    Connection* c = t_connection;
    if (c) c->pool->finish_response(*c);
}

// A response whose request body was not read ends the connection: what the
// client still sends would otherwise be parsed as the next request. The
// response goes out first, then FIN; the rest of the body is drained for a
// moment (so that closing does not reset the connection before the client
// read the answer), then the reading side is shut so httplib's next read ends.
void ConnectionPool::finish_response(Connection& c) {
    bool close_now = false;
    {
        std::lock_guard lock(m_mutex);
        c.in_handler = false;
        c.answering = false;
        c.head_bytes = 0;
        c.deadline = Clock::now() + seconds(m_options.keep_alive_s + m_options.head_timeout_s);
        close_now = c.close_after && c.fd >= 0;
        if (m_stopping && c.fd >= 0) {
            ::shutdown(c.fd, SHUT_RD);
            c.refuse_reads = true;
        }
    }
    if (!close_now) return;
    ::shutdown(c.fd, SHUT_WR);
    const auto until = Clock::now() + seconds(m_options.linger_s);
    std::size_t drained = 0;
    char buf[16384];
    while (drained < (std::size_t(8) << 20)) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
        if (left <= 0) break;
        pollfd p{c.fd, POLLIN, 0};
        if (::poll(&p, 1, int(left)) <= 0) break;
        const ssize_t n = ::recvfrom(c.fd, buf, sizeof buf, MSG_DONTWAIT, nullptr, nullptr);
        if (n <= 0) break;
        drained += std::size_t(n);
    }
    // Linux still delivers data that arrives after SHUT_RD; httplib would
    // parse it as the next request. Its reads end here instead.
    c.refuse_reads = true;
    ::shutdown(c.fd, SHUT_RD);
}

} // namespace pmd
