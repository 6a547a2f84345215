#pragma once
// Record blends reused among the samples of a block of pixels: a 2x2 quad
// in the first pass (one sample each at the default quality) and one pixel
// in the adaptive pass (16 samples). These samples mostly hit the same
// surface a pixel or so apart, while a record blend changes over the
// spacing of its records, tens of pixels: asking it again there repeats the
// k-NN search for a value that differs in the last bits. So, while a Scope
// is open on the thread, a blend asked at a point within kReuse (a quarter)
// of its blend radius of an earlier one of this block, with nearly the same
// normal, returns the earlier value.
//
// The memo lives and dies with one block's samples (the frame sampler opens
// it per quad at even whole-frame coordinates, per refined pixel and per
// round of a pixel, in a fixed order), so a pixel depends only on its
// block's samples: images stay the same whatever the thread count, the tile
// order, the region or the frames rendered before.
#include <glm/vec3.hpp>

#include <optional>

namespace pm::detail {

class LookupMemo {
public:
    static constexpr float kReuse = 0.25f;     // fraction of the blend radius
    static constexpr float kMinCos = 0.9995f;  // normals within ~1.8 degrees

    // Opens the memo on this thread for one block's samples, empties it on close.
    class Scope {
    public:
        Scope();
        ~Scope();
        Scope(const Scope&) = delete;
        Scope& operator=(const Scope&) = delete;
    };

    // An earlier value of `source`'s blend near (p, n) in this block, if any.
    static std::optional<glm::vec3> find(const void* source, const glm::vec3& p, const glm::vec3& n);
    // Keeps a blend's value; `radius` is the blend's radius at p. No-op outside a Scope.
    static void keep(const void* source, const glm::vec3& p, const glm::vec3& n, float radius, const glm::vec3& value);
};

} // namespace pm::detail
