#pragma once
// The environment light: an infinite light surrounding the scene, either a
// constant radiance or an equirectangular HDR image (Radiance .hdr or
// OpenEXR), importance sampled for direct light and photon emission and seen
// by camera rays and through specular paths.
//
// Orientation (the convention of three.js and the Khronos glTF sample viewer,
// in glTF's right-handed +Y-up world): image row 0 (top) is +Y, the bottom row
// -Y; the horizontal coordinate u in [0, 1) runs left to right with
// u = 0 (and 1) looking along -X, u = 0.25 along -Z, u = 0.5 (the image's
// centre) along +X and u = 0.75 along +Z. So a direction d maps to
// u = 0.5 + atan2(d.z, d.x) / (2 pi), v = acos(d.y) / pi.
#include <glm/vec3.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace pm {

struct Environment {
    // Constant radiance W/(sr m^2) per linear-sRGB channel, or, with an
    // image, the factor that multiplies the image's pixels.
    glm::vec3 radiance{1.0f};
    // A .hdr or .exr file (the format is told by its content, not its name).
    std::filesystem::path image_file;
    // Or the image's bytes in memory (an image carried inside a GLB); used
    // when image_file is empty.
    std::vector<unsigned char> image_bytes;

    bool has_image() const { return !image_file.empty() || !image_bytes.empty(); }
    static Environment constant(glm::vec3 radiance) { return Environment{radiance, {}, {}}; }
    static Environment from_file(std::filesystem::path file, glm::vec3 scale = glm::vec3(1.0f)) {
        return Environment{scale, std::move(file), {}};
    }
};

// The default light of a scene that has none (LoadOptions::default_light):
// a uniform white environment of this radiance, so that a white Lambertian
// surface anywhere shows radiance equal to its albedo.
inline constexpr float kDefaultEnvironmentRadiance = 1.0f;

} // namespace pm
