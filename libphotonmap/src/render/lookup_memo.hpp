#pragma once
// Record blends reused within one pixel's samples. The samples of a pixel
// (16 of them where the adaptive pass refines) mostly hit the same surface
// a fraction of a pixel apart, while a record blend changes over the
// spacing of its records, tens of pixels: asking it again there repeats
// the k-NN search for a value that differs in the last bits. So, while a
// PixelScope is open on the thread, a blend asked at a point within
// kReuse (a quarter) of its blend radius of an earlier one of this pixel, with nearly the
// same normal, returns the earlier value.
//
// The memo lives and dies with one pixel's samples (render.cpp opens it per
// pixel and pass), so a pixel still depends only on its own samples: images
// stay the same whatever the thread count, the tile order, the region or the
// frames rendered before.
#include <glm/vec3.hpp>

#include <optional>

namespace pm::detail {

class LookupMemo {
public:
    static constexpr float kReuse = 0.25f;     // fraction of the blend radius
    static constexpr float kMinCos = 0.9995f;  // normals within ~1.8 degrees

    // Opens the memo on this thread for one pixel's samples, empties it on close.
    class PixelScope {
    public:
        PixelScope();
        ~PixelScope();
        PixelScope(const PixelScope&) = delete;
        PixelScope& operator=(const PixelScope&) = delete;
    };

    // An earlier value of `source`'s blend near (p, n) in this pixel, if any.
    static std::optional<glm::vec3> find(const void* source, const glm::vec3& p, const glm::vec3& n);
    // Keeps a blend's value; `radius` is the blend's radius at p. No-op outside a PixelScope.
    static void keep(const void* source, const glm::vec3& p, const glm::vec3& n, float radius, const glm::vec3& value);
};

} // namespace pm::detail
