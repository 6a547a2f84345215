#include "progress_bar.hpp"

#include <cstdio>
#include <unistd.h>

namespace pm::cli {

void ProgressBar::update(std::string_view phase, double fraction) {
    if (!m_enabled) return;
    const int percent = int(fraction * 100.0);
    if (phase == m_phase && percent == m_last_percent) return;
    const bool tty = isatty(STDERR_FILENO);
    if (phase != m_phase) {
        m_phase = phase;
        m_last_percent = -1;
    }
    // Off a terminal, print whole steps only so logs stay readable.
    if (!tty && percent != 100 && percent / 25 == m_last_percent / 25) return;
    m_last_percent = percent;
    constexpr int kWidth = 30;
    const int filled = int(fraction * kWidth);
    std::string bar(std::size_t(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "%s%-22.*s [%s] %3d%%%s", tty ? "\r" : "", int(m_phase.size()), m_phase.data(), bar.c_str(),
                 percent, (!tty || percent >= 100) ? "\n" : "");
    std::fflush(stderr);
}

} // namespace pm::cli
