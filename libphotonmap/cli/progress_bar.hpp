#pragma once
// A one-line progress bar per phase on stderr.
#include <string>
#include <string_view>

namespace pm::cli {

class ProgressBar {
public:
    explicit ProgressBar(bool enabled) : m_enabled(enabled) {}
    void update(std::string_view phase, double fraction);

private:
    bool m_enabled;
    std::string m_phase;
    int m_last_percent = -1;
};

} // namespace pm::cli
