#pragma once
// Correlated multi-jittered sampling (Kensler 2013, "Correlated Multi-Jittered
// Sampling", Pixar tech memo 13-01): n = m x k points in the unit square, one
// per cell of an m x k grid *and* one per row of n thin rows and per column of
// n thin columns. A pixel's samples then resolve an axis-aligned edge to 1/n
// of the pixel instead of 1/sqrt(n) (plain stratified jitter: with 16 samples
// the light's straight outline kept a whole row of 4 samples' worth of noise).
#include <glm/vec2.hpp>

#include <cmath>
#include <cstdint>

namespace pm::detail {

// A pseudo-random permutation of [0, l) chosen by p (Kensler's hash, cycle-walking).
inline std::uint32_t kensler_permute(std::uint32_t i, std::uint32_t l, std::uint32_t p) {
    std::uint32_t w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    do {
        i ^= p;
        i *= 0xe170893du;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3fu;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1u | p >> 27;
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5;
    } while (i >= l);
    return (i + p) % l;
}

// Point s of n for the pattern p, jittered within its cell by u in [0, 1)^2.
// The grid is m columns by n / m rows, m the largest divisor of n not above
// sqrt(n) (a prime n is a Latin hypercube: n-rooks).
inline glm::vec2 multi_jitter(int s, int n, std::uint32_t p, glm::vec2 u) {
    if (n <= 1) return u;
    int m = int(std::sqrt(float(n)));
    while (m > 1 && n % m != 0) --m;
    const int k = n / m;
    const auto col = std::uint32_t(s % m), row = std::uint32_t(s / m);
    const float sx = float(kensler_permute(col, std::uint32_t(m), p * 0xa511e9b3u));
    const float sy = float(kensler_permute(row, std::uint32_t(k), p * 0x63d83595u));
    return {(float(col) + (sy + u.x) / float(k)) / float(m), (float(row) + (sx + u.y) / float(m)) / float(k)};
}

} // namespace pm::detail
