#include "progressive_job.hpp"

#include <photonmap/error.hpp>

#include <algorithm>

namespace pmd {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

ProgressiveJob::~ProgressiveJob() { abandon(); }

std::pair<double, double> ProgressiveJob::slice() {
    std::unique_lock lock(m_mutex);
    if (m_finished) return {-1.0, 0.0};
    m_pass_done = false;
    if (!m_started) {
        m_started = true;
        if (m_abandoned || frame.cancel->is_cancelled()) {
            m_finished = true;
            m_cv.notify_all();
            return {-1.0, 0.0};
        }
        m_started_at = Clock::now();
        // Created under the lock: abandon() sees either this thread or a
        // job that will never start one.
        m_runner = std::thread([this] { run(); });
    } else {
        m_granted = true;
        m_cv.notify_all();
    }
    // This worker is the pass's: it waits for it, so that the queue's
    // workers bound the passes running at once.
    m_cv.wait(lock, [&] { return m_pass_done || m_finished; });
    if (m_finished) return {-1.0, 0.0};
    const double left = time_budget > 0.0 ? std::max(0.0, time_budget - seconds_since(m_started_at)) : m_last_pass_s;
    return {m_last_pass_s, std::max(m_last_pass_s, left)};
}

void ProgressiveJob::dropped() {
    {
        std::lock_guard lock(m_mutex);
        m_abandoned = true;
    }
    m_cv.notify_all();
}

void ProgressiveJob::abandon() {
    {
        std::lock_guard lock(m_mutex);
        m_abandoned = true;
    }
    frame.cancel->cancel();
    m_cv.notify_all();
    // m_runner is only assigned under the lock while m_abandoned is false.
    if (m_runner.joinable()) m_runner.join();
}

std::optional<ProgressivePart> ProgressiveJob::next_part(std::chrono::milliseconds timeout) {
    std::unique_lock lock(m_mutex);
    m_cv.wait_for(lock, timeout, [&] { return m_part.has_value() || m_finished; });
    std::optional<ProgressivePart> p;
    p.swap(m_part);
    return p;
}

bool ProgressiveJob::done() const {
    std::lock_guard lock(m_mutex);
    return m_finished && !m_part;
}

std::exception_ptr ProgressiveJob::failure() const {
    std::lock_guard lock(m_mutex);
    return m_failure;
}

void ProgressiveJob::publish(const pm::Frame& mean, int pass, double pass_seconds, const std::string& stopped_by) {
    ProgressivePart part;
    FrameResult encoded;
    encode_frame(frame, mean, encoded); // LayerAbsent on the first pass ends the job
    part.bytes = std::move(encoded.bytes);
    part.content_type = std::move(encoded.content_type);
    part.layers = std::move(encoded.layers);
    part.pass = pass;
    part.error = mean.error;
    part.elapsed = seconds_since(frame.enqueued);
    part.pass_seconds = pass_seconds;
    part.last = !stopped_by.empty();
    part.stopped_by = stopped_by;
    {
        std::lock_guard lock(m_mutex);
        // A part not yet sent is replaced: only the newest refinement matters.
        m_part = std::move(part);
        m_last_published = !stopped_by.empty();
    }
    m_last_publish = Clock::now();
    m_cv.notify_all();
}

bool ProgressiveJob::on_pass(const pm::Frame& mean, const pm::PassReport& report) {
    if (pass_done) pass_done();
    if (frame.cancel->is_cancelled()) return false;
    const int pass = report.plan.pass;
    // The library's own rules, checked here first so that the last part
    // says it is the last (the library would stop after this call).
    std::string stop;
    if (max_passes > 0 && pass >= max_passes) stop = "max_passes";
    else if (target_error > 0.0 && report.error.rmse <= target_error) stop = "target_error";
    else if (time_budget > 0.0 && report.elapsed + report.pass_seconds > time_budget) stop = "time_budget";
    else if (charge && !charge(report.pass_seconds)) stop = "quota";
    if (!stop.empty() ||
        (stream && (pass == 1 || std::chrono::duration<double>(Clock::now() - m_last_publish).count() >= part_interval)))
        publish(mean, pass, report.pass_seconds, stop);
    if (!stop.empty()) return false;

    std::unique_lock lock(m_mutex);
    m_last_pass_s = report.pass_seconds;
    m_pass_done = true;
    m_cv.notify_all();
    // Between passes no worker is held: the job waits in the queue for its next turn.
    m_cv.wait(lock, [&] { return m_granted || m_abandoned; });
    if (m_abandoned) return false;
    m_granted = false;
    return true;
}

void ProgressiveJob::run() {
    try {
        pm::ProgressiveOptions o;
        o.render = render_options(frame);
        o.render.target_error = 0.0;
        o.render.time_budget = 0.0;
        // The same rules as on_pass applies; the library's apply only when a
        // wait for the queue pushed a pass past the time budget.
        o.max_passes = max_passes;
        o.time_budget = time_budget;
        o.target_error = target_error;
        if (o.max_passes == 0 && o.time_budget == 0.0 && o.target_error == 0.0) o.max_passes = 1;
        o.on_pass = [this](const pm::Frame& mean, const pm::PassReport& report) { return on_pass(mean, report); };
        const pm::Frame result = pm::render_progressive(*frame.assets->scene, *frame.assets->maps, frame.camera,
                                                        frame.settings, o);
        bool published = false, abandoned = false;
        {
            std::lock_guard lock(m_mutex);
            published = m_last_published;
            abandoned = m_abandoned;
        }
        if (!published) {
            if (abandoned || frame.cancel->is_cancelled()) throw pm::Cancelled();
            // The library stopped on its own (a wait for the queue took the
            // time budget): the mean so far is the last part.
            const char* why = result.stopped_by == pm::StopRule::target_error ? "target_error"
                              : result.stopped_by == pm::StopRule::samples    ? "max_passes"
                                                                              : "time_budget";
            publish(result, result.passes, m_last_pass_s, why);
        }
    } catch (...) {
        std::lock_guard lock(m_mutex);
        m_failure = std::current_exception();
    }
    {
        std::lock_guard lock(m_mutex);
        m_finished = true;
    }
    m_cv.notify_all();
}

} // namespace pmd
