#pragma once
// Runs work in a TBB arena of the requested size (0: all hardware threads).
#include <photonmap/settings.hpp>

#include <oneapi/tbb/task_arena.h>
#include <utility>

namespace pm::detail {

template <class F>
auto run_in_arena(const ThreadSettings& threads, F&& f) {
    oneapi::tbb::task_arena arena(threads.threads > 0 ? threads.threads : oneapi::tbb::task_arena::automatic);
    return arena.execute(std::forward<F>(f));
}

} // namespace pm::detail
