// The invariant under every case: photon powers sum to the emitted power, and
// the photons of each light carry it over exactly the region the power was
// computed for, so that the photon density equals the light's irradiance.
#include "stress_support.hpp"

#include "photons/photon_tracer.hpp"
#include "scene/light_sampling.hpp"

#include <gtest/gtest.h>

TEST(LightPower, EveryLightTypeSharesItsPowerExactly) {
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(0.5f)), true);
    b.point_light({0.2f, 0.1f, 0.0f}, {1.0f, 0.5f, 0.25f}, 3.0f);
    b.spot_light({0.0f, 0.5f, 0.0f}, pm::test::look_rotation({0, -1, 0}), 7.0f, 0.2f, 0.6f);
    b.directional_light(pm::test::look_rotation(glm::normalize(glm::vec3(0.2f, -1.0f, 0.1f))), 2.0f);
    b.quad({-0.2f, 0.99f, -0.2f}, {0.2f, 0.99f, -0.2f}, {0.2f, 0.99f, 0.2f}, {-0.2f, 0.99f, 0.2f},
           b.emissive(glm::vec3(4.0f)));
    const auto scene = b.load();
    ASSERT_EQ(scene->lights().size(), 4u);
    const std::uint64_t n = 100'003;
    const auto counts = pm::detail::allocate_photons(scene->lights(), n);
    std::uint64_t total = 0;
    glm::dvec3 carried(0.0);
    for (std::size_t i = 0; i < counts.size(); ++i) {
        total += counts[i];
        carried += glm::dvec3(scene->lights()[i].power / float(counts[i])) * double(counts[i]);
    }
    EXPECT_EQ(total, n);
    glm::dvec3 emitted(0.0);
    for (const auto& l : scene->lights()) emitted += glm::dvec3(l.power);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(carried[c] / emitted[c], 1.0, 1e-6);
}

TEST(LightPower, DirectionalPhotonsLeaveFromTheDiskTheirPowerCounts) {
    // Regression: the power was E pi r^2 for r = half the diagonal, but the
    // photons left from a disk 1.001 r wide: the photon density, and so the
    // global map, was E / 1.002.
    pm::test::GltfBuilder b;
    b.box({-3, -1, -2}, {1, 2, 5}, b.diffuse(glm::vec3(0.5f)), true);
    const glm::vec3 dir = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
    b.directional_light(pm::test::look_rotation(dir), 2.0f);
    const auto scene = b.load();
    const pm::Light& l = scene->lights()[0];
    const float disk = std::sqrt(l.power.x / (float(M_PI) * l.intensity.x)); // the radius the power counts
    const glm::vec3 c = scene->bounds().center();
    float widest = 0.0f;
    for (std::uint64_t i = 0; i < 200'000; ++i) {
        pm::detail::Rng rng(1, pm::detail::RngDomain::tests, i);
        const pm::detail::EmittedRay e = pm::detail::sample_emission(scene->data(), 0, rng);
        ASSERT_NEAR(glm::length(e.dir - l.direction), 0.0f, 1e-6f);
        const glm::vec3 off = e.origin - c;
        widest = std::max(widest, glm::length(off - glm::dot(off, l.direction) * l.direction));
    }
    // Uniform over the disk: 200k samples reach within 1e-5 of its rim.
    EXPECT_LE(widest, disk * (1.0f + 1e-5f));
    EXPECT_GE(widest, disk * (1.0f - 1e-4f));
    // And the disk covers the scene's bounding sphere.
    EXPECT_GE(disk, 0.5f * scene->bounds().diagonal());
}
