#pragma once
// A progressive frame (pm::render_progressive) as work for the render queue.
// The library runs all passes in one call, so the call runs on a thread of
// its own and every pass waits there for a turn in the queue: one slice per
// pass, during which the render worker that took the slice waits for the
// pass to end. A progressive frame therefore holds at most one worker, only
// while a pass runs, and between passes the other tenants' frames (and
// bands) take their turns by the queue's fair order. The passes' stopping
// rules are checked here after each pass, so that the part of the last pass
// is known to be the last when it is published.
#include "frame_job.hpp"

#include <photonmap/progressive.hpp>

#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

namespace pmd {

// One refinement, encoded.
struct ProgressivePart {
    std::string bytes;
    std::string content_type;
    std::string layers;
    int pass = 0;                // passes averaged in this image
    pm::ErrorEstimate error;     // of this image (the running mean)
    double elapsed = 0.0;        // seconds since the frame was queued
    double pass_seconds = 0.0;   // the last pass alone
    bool last = false;           // no part follows
    // With `last`: max_passes, target_error, time_budget, or quota (the
    // tenant's --quota-work-seconds ran out before the next pass).
    std::string stopped_by;
};

class ProgressiveJob {
public:
    // What to render and how to encode it; its cancel token cancels the pass
    // running. Its own stopping rules are not used.
    FrameJob frame;
    int max_passes = 0;
    double time_budget = 0.0;
    double target_error = 0.0;
    // Publish a part for every pass at most this often (the last and the
    // first always); false `stream`: the last alone (a converged frame).
    bool stream = true;
    double part_interval = 0.5;
    // Asked before each pass after the first with the last pass's seconds
    // (the next one's prediction); false ends the passes (stopped_by quota).
    std::function<bool(double seconds)> charge;
    std::function<void()> pass_done; // after every pass (metrics)

    ProgressiveJob() = default;
    ProgressiveJob(const ProgressiveJob&) = delete;
    ProgressiveJob& operator=(const ProgressiveJob&) = delete;
    ~ProgressiveJob(); // abandon()

    // The render queue's slice (RenderQueue::Job::slice): starts the passes
    // or lets the next one run, and returns when it ended: the predicted
    // seconds of the next pass (negative when none follows) and of the
    // time budget left.
    std::pair<double, double> slice();
    // The queue dropped the job (shutdown): no further pass runs.
    void dropped();

    // The newest part not yet taken, waiting up to `timeout` for one.
    std::optional<ProgressivePart> next_part(std::chrono::milliseconds timeout);
    // No part will come any more (done() with no part left: the passes failed or were cancelled).
    bool done() const;
    // Why the passes ended without a last part (null when they did not).
    std::exception_ptr failure() const;
    // The client is gone: cancels the pass running, ends the passes and
    // waits for their thread. Safe to call more than once.
    void abandon();

private:
    using Clock = std::chrono::steady_clock;
    void run();
    bool on_pass(const pm::Frame& mean, const pm::PassReport& report);
    void publish(const pm::Frame& mean, int pass, double pass_seconds, const std::string& stopped_by);

    mutable std::mutex m_mutex;
    std::condition_variable m_cv;
    std::thread m_runner;
    bool m_started = false;    // the runner thread exists (or never will: m_finished)
    bool m_granted = false;    // the queue gave the next pass its turn
    bool m_pass_done = false;  // the pass of the current slice ended
    bool m_finished = false;   // the runner returned
    bool m_abandoned = false;  // no further pass may run
    bool m_last_published = false;
    double m_last_pass_s = 0.0;
    std::optional<ProgressivePart> m_part; // newest not taken
    std::exception_ptr m_failure;
    Clock::time_point m_last_publish{};
    Clock::time_point m_started_at{};
};

} // namespace pmd
