// Analytic highlight: a rough metal plane under a point light, seen near the
// mirror direction. Nothing else is in the scene, so every pixel is single
// scattering of the point light on the glTF conductor (metallic 1):
//
//   L_o = f(wi, wo) I cos_i / d^2,   f = F D V,   V = G2 / (4 cos_o cos_i)
//   F = F0 + (1 - F0) (1 - |v.h|)^5, F0 = baseColor            (Schlick)
//   D = a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2),  a = roughness^2  (GGX)
//   V = 0.5 / (cos_i sqrt(cos_o^2 (1 - a^2) + a^2) + cos_o sqrt(cos_i^2 (1 - a^2) + a^2))
//                                        (height-correlated Smith, glTF 2.0 Appendix B)
//
// The closed form is written here from the spec, not from the library's BSDF,
// and averaged over each pixel's footprint (the renderer's box filter) on a
// 12 x 12 grid of the pixel, through the documented pinhole camera (row 0 at the top).
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace {

constexpr float kIntensity = 1.0f; // W/sr, white
const glm::vec3 kLight(-1.0f, 1.0f, 0.0f);
const glm::vec3 kEye(1.0f, 1.0f, 0.0f);
const glm::dvec3 kBase(0.9, 0.6, 0.3);
constexpr int kSize = 33; // odd: the centre pixel looks at the mirror point (the origin)

glm::dvec3 closed_form(glm::dvec3 p, double roughness) {
    const glm::dvec3 n(0, 1, 0), wi = glm::normalize(glm::dvec3(kLight) - p), wo = glm::normalize(glm::dvec3(kEye) - p);
    const glm::dvec3 h = glm::normalize(wi + wo);
    const double ci = glm::dot(n, wi), co = glm::dot(n, wo), nh = glm::dot(n, h), vh = std::abs(glm::dot(wo, h));
    const double a = roughness * roughness, a2 = a * a;
    const double d = a2 / (M_PI * std::pow(nh * nh * (a2 - 1.0) + 1.0, 2));
    const double v = 0.5 / (ci * std::sqrt(co * co * (1.0 - a2) + a2) + co * std::sqrt(ci * ci * (1.0 - a2) + a2));
    const glm::dvec3 f = kBase + (glm::dvec3(1.0) - kBase) * std::pow(1.0 - vh, 5.0);
    const double dist2 = glm::dot(glm::dvec3(kLight) - p, glm::dvec3(kLight) - p);
    return f * d * v * double(kIntensity) * ci / dist2;
}

// The closed form averaged over pixel (px, py) of the camera.
glm::dvec3 pixel_closed_form(const pm::Camera& cam, int px, int py, double roughness) {
    const glm::dvec3 fwd(cam.forward), up(cam.up), right = glm::normalize(glm::cross(fwd, up));
    const double t = std::tan(0.5 * double(cam.yfov));
    constexpr int kSub = 12;
    glm::dvec3 sum(0.0);
    for (int j = 0; j < kSub; ++j)
        for (int i = 0; i < kSub; ++i) {
            const double x = px + (i + 0.5) / kSub, y = py + (j + 0.5) / kSub;
            const glm::dvec3 dir = glm::normalize(fwd + (2.0 * x / kSize - 1.0) * t * right + (1.0 - 2.0 * y / kSize) * t * up);
            const double dist = -double(kEye.y) / dir.y; // the plane y = 0
            sum += closed_form(glm::dvec3(kEye) + dist * dir, roughness);
        }
    return sum / double(kSub * kSub);
}

} // namespace

TEST(GlossyHighlight, RoughMetalPlaneUnderPointLightMatchesClosedFormGgx) {
    for (const float roughness : {0.1f, 0.3f, 0.6f}) {
        SCOPED_TRACE("roughness " + std::to_string(roughness));
        pm::test::GltfBuilder b;
        const float s = 20.0f;
        b.quad({-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s},
               b.mirror(glm::vec3(kBase.x, kBase.y, kBase.z), roughness));
        b.point_light(kLight, glm::vec3(1.0f), kIntensity);
        const auto scene = b.load();
        // The view spans a few lobe widths: 8 a in angle (a = roughness^2), at least 0.06 rad.
        const float a = roughness * roughness;
        const pm::Camera cam = pm::Camera::look_at(kEye, {0, 0, 0}, {0, 1, 0}, std::clamp(8.0f * a, 0.06f, 1.0f));
        pm::PhotonSettings ps;
        ps.global_photons = 1000;
        ps.caustic_photons = 1000;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        pm::RenderSettings rs;
        rs.width = rs.height = kSize;
        rs.spp = 64;
        const pm::Frame f = pm::render(*scene, *maps, cam, rs);
        const pm::Image& img = f.layer(pm::Layer::combined);

        // Every pixel whose closed form is at least 10 % of the peak: the
        // mirror direction and the lobe around it.
        const glm::dvec3 peak = pixel_closed_form(cam, kSize / 2, kSize / 2, roughness);
        int checked = 0;
        double worst = 0.0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const glm::dvec3 want = pixel_closed_form(cam, x, y, roughness);
                if (want.x < 0.1 * peak.x) continue;
                ++checked;
                for (int c = 0; c < 3; ++c) {
                    const double got = img.rgb[(std::size_t(y) * kSize + x) * 3 + c];
                    const double rel = got / want[c] - 1.0;
                    worst = std::max(worst, std::abs(rel));
                    EXPECT_NEAR(rel, 0.0, 0.02) << "pixel (" << x << ", " << y << ") channel " << c << ": " << got
                                                << " rendered, " << want[c] << " closed form";
                }
            }
        EXPECT_GE(checked, 25) << "the lobe must cover a neighbourhood of the mirror direction";
        std::printf("roughness %.1f: peak %.4g %.4g %.4g (closed form), %d pixels within %.2f %% (worst)\n",
                    roughness, peak.x, peak.y, peak.z, checked, 100.0 * worst);
    }
}
