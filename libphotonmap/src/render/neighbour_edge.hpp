#pragma once
// The adaptive pass's edge rule: a pixel whose 3x3 neighbourhood (within the
// w x h frame) differs from it by more than 4 x the adaptive target, an edge
// its first samples may have missed inside it. `mean_at(x, y)` is a pixel's
// mean channel.
#include <cmath>

namespace pm::detail {

template <class MeanAt>
bool differs_from_neighbours(int x, int y, int w, int h, float target, const MeanAt& mean_at) {
    const float m = mean_at(x, y);
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
            if (std::abs(mean_at(nx, ny) - m) > 4.0f * target) return true;
        }
    return false;
}

} // namespace pm::detail
