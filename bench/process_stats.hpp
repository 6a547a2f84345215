#pragma once
// What the benchmarks record beside wall time: the process's CPU seconds
// (all threads; with the wall time, what the machine's other work took from
// it) and the machine's 1-minute load average.
#include <sys/resource.h>

#include <fstream>

namespace pm::bench {

inline double cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

inline double load_average() {
    double l = 0.0;
    std::ifstream("/proc/loadavg") >> l;
    return l;
}

} // namespace pm::bench
