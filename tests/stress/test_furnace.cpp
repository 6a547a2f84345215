// Case 1, the white furnace: a closed box whose inner walls emit radiance Le
// and reflect diffusely with albedo a. Radiance is Le / (1 - a) everywhere
// (a = 0.5 -> 2, a = 0.8 -> 5). With the method's components:
//   emitted = Le, direct = a Le (the walls' emission, by shadow rays),
//   indirect = a^2 L (final gather of light reflected at least once),
//   photons view = a L (the global map stores every diffuse hit, direct too),
// so emitted + direct + indirect = emitted + photons = Le / (1 - a).
#include "stress_support.hpp"

#include <gtest/gtest.h>

namespace {

constexpr float kLe = 1.0f;

std::shared_ptr<const pm::Scene> furnace(float albedo) {
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.emissive(glm::vec3(kLe), glm::vec3(albedo)), true);
    // From the centre the view (yfov 0.8) covers |x|, |y| < 0.42 of the -Z wall: no edges.
    b.camera({0, 0, 0}, {0, 0, 0, 1}, 0.8f);
    return b.load();
}

pm::PhotonSettings furnace_photons(std::uint64_t n, int k, std::uint64_t seed = 1) {
    pm::PhotonSettings ps;
    ps.global_photons = n;
    ps.global_k = k;
    // A walk of albedo 0.8 needs ~100 bounces before 0.8^depth is negligible
    // (0.8^200 = 4e-20); the default 16 would lose 0.8^16 = 2.8% of the light.
    ps.max_depth = 200;
    ps.seed = seed;
    return ps;
}

struct FurnaceResult {
    double global_map;  // emitted + photons view, centre of the frame
    double gathered;    // combined (emitted + direct + final gather)
    double direct;
    double indirect;
    double indirect_rms; // per-pixel RMS error of the final gather against a^2 Le / (1 - a)
};

FurnaceResult run(const pm::Scene& scene, float albedo, std::uint64_t photons, int k, std::uint64_t seed,
                  int gather_rays) {
    const auto maps = pm::PhotonMaps::build(scene, furnace_photons(photons, k, seed));
    EXPECT_TRUE(pm::stress::photons_ok(*maps));
    pm::RenderSettings rs = pm::stress::small_render(24, 4, gather_rays);
    rs.seed = seed;
    const pm::Frame f = pm::render(scene, *maps, scene.camera(0), rs);
    EXPECT_TRUE(pm::stress::frame_ok(f));
    const pm::Image& indirect = f.layer(pm::Layer::indirect);
    const double expected = albedo * albedo * kLe / (1.0 - albedo);
    double se = 0.0;
    for (float v : indirect.rgb) se += (v - expected) * (v - expected);
    return {pm::stress::mean(f.layer(pm::Layer::emitted)) + pm::stress::mean(f.layer(pm::Layer::photons)),
            pm::stress::mean(f.layer(pm::Layer::combined)), pm::stress::mean(f.layer(pm::Layer::direct)),
            pm::stress::mean(indirect), std::sqrt(se / double(indirect.rgb.size()))};
}

} // namespace

TEST(Furnace, RadianceIsLeOverOneMinusAlbedo) {
    for (float albedo : {0.5f, 0.8f}) {
        SCOPED_TRACE("albedo " + std::to_string(albedo));
        const auto scene = furnace(albedo);
        const double expected = kLe / (1.0 - albedo); // 2 and 5
        const FurnaceResult r = run(*scene, albedo, 60'000, 64, 1, 16);
        // The k-nearest estimate at a stored photon is biased by k / (k - 2)
        // (+3% at k = 64, on the reflected part only): 5% covers it and noise.
        EXPECT_NEAR(r.global_map / expected, 1.0, 0.05) << "global-map estimate";
        EXPECT_NEAR(r.gathered / expected, 1.0, 0.05) << "final-gathered image";
        EXPECT_NEAR(r.direct / (albedo * kLe), 1.0, 0.05) << "direct = a Le";
        EXPECT_NEAR(r.indirect / (albedo * albedo * expected), 1.0, 0.06) << "indirect = a^2 L";
    }
}

TEST(Furnace, PhotonPowersSumToTheEmittedPowerTimesTheWalk) {
    // Every photon of a closed box hits a wall: stored power = Phi / (1 - a)
    // in expectation, Phi = Le pi A (one-sided emitter of area A = 24).
    const float albedo = 0.5f;
    const auto scene = furnace(albedo);
    ASSERT_EQ(scene->lights().size(), 1u);
    const double phi = kLe * M_PI * 24.0;
    EXPECT_NEAR(scene->lights()[0].power.x / phi, 1.0, 1e-5);
    const auto maps = pm::PhotonMaps::build(*scene, furnace_photons(40'000, 16));
    const glm::dvec3 stored = pm::stress::stored_power(maps->data().global);
    EXPECT_NEAR(stored.x / (phi / (1.0 - albedo)), 1.0, 0.02);
    // Grey walls, grey light: Russian roulette never rescales, so no photon
    // ever carries more than its emitted share.
    EXPECT_LE(pm::stress::max_photon_power(maps->data().global), float(phi / 40'000.0) * (1.0f + 1e-5f));
}

// Error falls as photons grow: k grows with the photon count (k ~ N^(3/4)),
// so both the noise (~1/sqrt(k)) and the k/(k-2) bias shrink.
TEST(FurnaceSlow, ErrorFallsAsPhotonsGrow) {
    const float albedo = 0.5f;
    const auto scene = furnace(albedo);
    const double expected = kLe / (1.0 - albedo);
    double small_map = 0.0, large_map = 0.0, small_rms = 0.0, large_rms = 0.0;
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
        const FurnaceResult s = run(*scene, albedo, 4'000, 8, seed, 4);
        const FurnaceResult l = run(*scene, albedo, 64'000, 64, seed, 4);
        small_map += std::abs(s.global_map - expected);
        large_map += std::abs(l.global_map - expected);
        small_rms += s.indirect_rms;
        large_rms += l.indirect_rms;
    }
    EXPECT_LT(large_map, 0.5 * small_map) << "global-map estimate does not converge";
    EXPECT_LT(large_rms, 0.7 * small_rms) << "final-gathered image does not converge";
    EXPECT_LT(large_map / 2.0, 0.05 * expected);
}
