#pragma once
// The media a path travels in (KHR_materials_volume): a small stack of the
// solid transmissive materials it is inside, innermost on top. Every segment
// is attenuated by Beer-Lambert with the innermost medium's sigma_a, whatever
// the segment ends on (a diffuse object inside glass, an emitter, the glass's
// own far side). A refraction through a solid's front enters it, through its
// back leaves it; reflections stay in the medium they started in.
//
// Overlapping volumes: the region two solids share takes the one entered
// last (no summed coefficients). Exterior IOR stays 1 at every interface
// (nesting changes absorption, not refraction).
#include "surface.hpp"

#include <photonmap/material.hpp>

#include <glm/exponential.hpp>
#include <glm/vec3.hpp>
#include <array>
#include <cmath>

namespace pm::detail {

// A surface that bounds a medium: transmissive, not thin-walled, not metal.
inline bool bounds_medium(const Material& m) { return !m.thin_walled && m.transmission > 0.0f && m.metallic < 1.0f; }

// exp(-sigma t) per channel without NaN: t = 0 or sigma = 0 give 1, an
// infinite segment (a ray escaping from inside an open "volume") gives 0.
inline glm::vec3 beer_lambert(const glm::vec3& sigma, float t) {
    glm::vec3 tr(1.0f);
    if (!(t > 0.0f)) return tr;
    for (int c = 0; c < 3; ++c)
        if (sigma[c] > 0.0f) tr[c] = std::isfinite(t) ? std::exp(-sigma[c] * t) : 0.0f;
    return tr;
}

class MediumStack {
public:
    static constexpr int kCapacity = 4; // deeper nesting ignores the innermost extra levels (documented)

    bool empty() const { return m_size == 0; }
    int size() const { return m_size; }
    const Material* innermost() const { return m_size ? m_entries[std::size_t(m_size - 1)] : nullptr; }

    // Attenuation over a segment of length t in the innermost medium.
    glm::vec3 transmittance(float t) const {
        return m_size ? beer_lambert(innermost()->sigma_a, t) : glm::vec3(1.0f);
    }

    void enter(const Material* m) {
        if (m_size < kCapacity) m_entries[std::size_t(m_size++)] = m;
    }
    // Leaves the most recently entered instance of m; leaving a medium the
    // path was not known to be in (open or inconsistent meshes) changes nothing.
    void leave(const Material* m) {
        for (int i = m_size - 1; i >= 0; --i)
            if (m_entries[std::size_t(i)] == m) {
                for (int j = i; j + 1 < m_size; ++j) m_entries[std::size_t(j)] = m_entries[std::size_t(j + 1)];
                --m_size;
                return;
            }
    }
    // The media after a transmission (refraction) through surface s.
    MediumStack crossed(const Surface& s) const {
        MediumStack out = *this;
        if (s.material && bounds_medium(*s.material) && !s.params.thin_walled) {
            if (s.front) out.enter(s.material);
            else out.leave(s.material);
        }
        return out;
    }

private:
    std::array<const Material*, kCapacity> m_entries{};
    int m_size = 0;
};

} // namespace pm::detail
