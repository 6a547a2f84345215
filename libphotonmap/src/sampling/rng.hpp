#pragma once
// Counter-based randomness: every photon and every pixel sample owns a stream
// derived from (seed, domain, index), never from the thread that runs it, so
// images do not depend on scheduling or thread count.
#include <cstdint>

namespace pm::detail {

inline std::uint64_t mix64(std::uint64_t z) {
    // splitmix64 finaliser: a bijective, well-avalanched hash
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

// Domains keep the streams of different passes apart.
enum class RngDomain : std::uint64_t {
    global_photons = 1, caustic_photons = 2, pixels = 3, analysis = 4, tests = 5,
    gather_records = 6,
    // Dithers for the unbiased rounding of stored values (photons/shared_exponent.hpp).
    global_photon_rounding = 7, caustic_photon_rounding = 8, irradiance_rounding = 9,
    // Samples a frame's error estimate takes at probe pixels, and the extra
    // rounds a stopping rule adds: streams apart from the image's first passes.
    error_probes = 10, sample_rounds = 11,
    // Photons traced only for where the caustic records sit (photons/map_caches.hpp).
    caustic_record_sites = 12
};

// PCG32 (O'Neill): small state, good statistics, cheap to seed per path.
class Rng {
public:
    Rng(std::uint64_t seed, RngDomain domain, std::uint64_t index) {
        const std::uint64_t s = mix64(seed ^ mix64(std::uint64_t(domain) * 0x100000001b3ULL));
        m_inc = (mix64(s ^ 0x6a09e667f3bcc909ULL) << 1u) | 1u;
        m_state = 0;
        next_u32();
        m_state += mix64(s + mix64(index));
        next_u32();
    }

    std::uint32_t next_u32() {
        const std::uint64_t old = m_state;
        m_state = old * 6364136223846793005ULL + m_inc;
        const auto xorshifted = std::uint32_t(((old >> 18u) ^ old) >> 27u);
        const auto rot = std::uint32_t(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }

    // Uniform in [0, 1): 24 random bits so the result is never rounded up to 1.
    float uniform() { return float(next_u32() >> 8) * 0x1p-24f; }

private:
    std::uint64_t m_state = 0;
    std::uint64_t m_inc = 1;
};

} // namespace pm::detail
