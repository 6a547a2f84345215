// The environment light's sampler: orientation of the equirectangular map,
// chi-square tests of the 2-D distribution and of the solid-angle sampler,
// unbiasedness, and importance sampling against uniform sampling (the
// variance table printed here is the one in the README).
#include "../support/chi2.hpp"
#include "../support/hdr_images.hpp"

#include "render/environment_direct.hpp"
#include "sampling/distribution_2d.hpp"
#include "sampling/rng.hpp"
#include "sampling/warps.hpp"
#include "scene/environment_map.hpp"

#include <photonmap/error.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

namespace {

using pm::detail::EnvironmentMap;
using pm::detail::Rng;
using pm::detail::RngDomain;
using pm::detail::kPi;

constexpr double kAlpha = 0.01;

// A sky: blue gradient brighter towards the zenith, a dim ground and a small
// sun of radiance 2000 in 2 x 2 pixels of a 128 x 64 map (0.05 % of the sphere).
pm::Image sky_with_sun() {
    const int w = 128, h = 64;
    pm::Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = &img.rgb[(std::size_t(y) * w + x) * 3];
            const float t = float(y) / float(h);
            if (t < 0.5f) {
                p[0] = 0.3f + 0.4f * t, p[1] = 0.5f + 0.4f * t, p[2] = 1.0f;
            } else {
                p[0] = p[1] = p[2] = 0.1f;
            }
        }
    for (int y = 14; y < 16; ++y)
        for (int x = 80; x < 82; ++x)
            for (int c = 0; c < 3; ++c) img.rgb[(std::size_t(y) * w + x) * 3 + c] = 2000.0f;
    return img;
}

// Exact irradiance at an upward (+Y) surface under a piecewise-constant map
// whose height is even (the horizon is a row boundary): each pixel row spans
// theta0..theta1 and contributes L dphi (sin^2 theta1 - sin^2 theta0) / 2.
double irradiance_up(const pm::Image& img, float scale = 1.0f) {
    double e = 0.0;
    for (int y = 0; y < img.height / 2; ++y) {
        const double t0 = M_PI * y / img.height, t1 = M_PI * (y + 1) / img.height;
        const double band = (2.0 * M_PI / img.width) * 0.5 * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0));
        for (int x = 0; x < img.width; ++x) {
            const float* p = &img.rgb[(std::size_t(y) * img.width + x) * 3];
            e += band * (p[0] + p[1] + p[2]) / 3.0;
        }
    }
    return e * scale;
}

float mean3(const glm::vec3& v) { return (v.x + v.y + v.z) / 3.0f; }

} // namespace

TEST(EnvironmentOrientation, ImageCentreLooksAlongPlusXAndTopIsUp) {
    using pm::detail::direction_to_equirect;
    using pm::detail::equirect_to_direction;
    auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-5f; };
    EXPECT_TRUE(near(equirect_to_direction({0.5f, 0.5f}), {1, 0, 0}));
    EXPECT_TRUE(near(equirect_to_direction({0.25f, 0.5f}), {0, 0, -1}));
    EXPECT_TRUE(near(equirect_to_direction({0.75f, 0.5f}), {0, 0, 1}));
    EXPECT_TRUE(near(equirect_to_direction({0.0f, 0.5f}), {-1, 0, 0}));
    EXPECT_TRUE(near(equirect_to_direction({0.3f, 0.0f}), {0, 1, 0}));
    EXPECT_NEAR(direction_to_equirect({0, -1, 0}).y, 1.0f, 1e-6f);
    EXPECT_NEAR(direction_to_equirect({0, 0, -1}).x, 0.25f, 1e-6f);
    // Round trip over the sphere.
    Rng rng(3, RngDomain::tests, 0);
    for (int i = 0; i < 1000; ++i) {
        const glm::vec3 d = pm::detail::sample_sphere_rejection(rng);
        EXPECT_TRUE(near(equirect_to_direction(direction_to_equirect(d)), d)) << d.x << " " << d.y << " " << d.z;
    }
}

TEST(EnvironmentOrientation, LookupFollowsTheImage) {
    // One bright pixel column block at u in [0.5, 0.5625): seen along +X only.
    const EnvironmentMap env(pm::test::patch_image(16, 8, 8, 9, 3, 5, 4.0f), glm::vec3(1.0f), "patch");
    EXPECT_EQ(env.radiance(glm::normalize(glm::vec3(1, 0.01f, 0.05f))).x, 4.0f);
    EXPECT_EQ(env.radiance({-1, 0, 0}).x, 0.0f);
    EXPECT_EQ(env.radiance({0, 0, 1}).x, 0.0f);
}

TEST(Distribution2D, ChiSquareAgainstItsCells) {
    const std::size_t nu = 12, nv = 7;
    std::vector<double> w(nu * nv);
    Rng wr(1, RngDomain::tests, 99);
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = (i % 5 == 0) ? 0.0 : double(wr.uniform()) * 3.0;
    const pm::detail::Distribution2D d(w, nu, nv);
    double total = 0.0;
    for (double x : w) total += x;
    const int n = 200'000;
    std::vector<double> obs(w.size(), 0.0), expected(w.size());
    Rng rng(7, RngDomain::tests, 1);
    for (int i = 0; i < n; ++i) {
        const auto s = d.sample({rng.uniform(), rng.uniform()});
        const std::size_t cell = std::size_t(s.uv.y * nv) * nu + std::size_t(s.uv.x * nu);
        ASSERT_GT(w[cell], 0.0) << "sampled a zero-weight cell";
        EXPECT_NEAR(s.pdf, d.pdf(s.uv), 1e-9 * s.pdf);
        obs[cell] += 1.0;
    }
    for (std::size_t i = 0; i < w.size(); ++i) {
        expected[i] = n * w[i] / total;
        EXPECT_NEAR(d.pdf({(float(i % nu) + 0.5f) / nu, (float(i / nu) + 0.5f) / nv}), w[i] / total * nu * nv, 1e-9);
    }
    const auto r = pm::test::chi2_test(obs, expected);
    EXPECT_GT(r.p_value, kAlpha) << "chi2 " << r.statistic << " dof " << r.dof << "\n" << r.table;
}

// Directions from EnvironmentMap::sample binned in equal-solid-angle cells
// (z = cos(theta) x phi, not aligned with the image's pixels) against the
// integral of its pdf() over each cell.
TEST(EnvironmentSampler, ChiSquareInSolidAngle) {
    const EnvironmentMap env(sky_with_sun(), glm::vec3(1.0f), "sky");
    const int nz = 10, nphi = 20, n = 300'000;
    std::vector<double> obs(nz * nphi, 0.0), expected(nz * nphi, 0.0);
    auto cell_of = [&](const glm::vec3& d) {
        const int iz = std::min(nz - 1, int((d.y + 1.0f) * 0.5f * nz));
        float phi = std::atan2(d.z, d.x) + kPi;
        const int ip = std::min(nphi - 1, int(phi / (2.0f * kPi) * nphi));
        return iz * nphi + ip;
    };
    Rng rng(11, RngDomain::tests, 2);
    for (int i = 0; i < n; ++i) {
        const pm::detail::EnvironmentSample s = env.sample({rng.uniform(), rng.uniform()});
        ASSERT_GT(s.pdf, 0.0f);
        EXPECT_NEAR(s.pdf, env.pdf(s.dir), 1e-3f * s.pdf);
        obs[cell_of(s.dir)] += 1.0;
    }
    // Midpoint rule on a fine grid in (z, phi), where d(omega) = dz dphi.
    const int sub = 96;
    for (int iz = 0; iz < nz; ++iz)
        for (int ip = 0; ip < nphi; ++ip) {
            double sum = 0.0;
            for (int a = 0; a < sub; ++a)
                for (int b = 0; b < sub; ++b) {
                    const double z = -1.0 + 2.0 * (iz + (a + 0.5) / sub) / nz;
                    const double phi = -M_PI + 2.0 * M_PI * (ip + (b + 0.5) / sub) / nphi;
                    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
                    sum += env.pdf(glm::vec3(float(r * std::cos(phi)), float(z), float(r * std::sin(phi))));
                }
            expected[iz * nphi + ip] = n * sum * (2.0 / nz) * (2.0 * M_PI / nphi) / (sub * sub);
        }
    const auto r = pm::test::chi2_test(obs, expected);
    EXPECT_GT(r.p_value, kAlpha) << "chi2 " << r.statistic << " dof " << r.dof << "\n" << r.table;
}

TEST(EnvironmentSampler, UnbiasedAndNormalised) {
    const pm::Image img = sky_with_sun();
    const EnvironmentMap env(img, glm::vec3(2.0f, 1.0f, 0.5f), "sky");
    // E[L / pdf] is the integral of L over the sphere (what the photons' power uses).
    glm::dvec3 sum(0.0);
    const int n = 200'000;
    Rng rng(5, RngDomain::tests, 3);
    for (int i = 0; i < n; ++i) {
        const auto s = env.sample({rng.uniform(), rng.uniform()});
        sum += glm::dvec3(s.radiance / s.pdf);
    }
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / n, env.integral()[c], 0.01 * env.integral()[c]) << c;
    // The pdf integrates to one over the sphere (midpoint rule in z = cos(theta)
    // and phi, where d(omega) = dz dphi; fine enough to resolve the sun).
    double mass = 0.0;
    const int nz = 1024, nphi = 2048;
    for (int iz = 0; iz < nz; ++iz)
        for (int ip = 0; ip < nphi; ++ip) {
            const double z = -1.0 + 2.0 * (iz + 0.5) / nz, phi = 2.0 * M_PI * (ip + 0.5) / nphi;
            const double r = std::sqrt(1.0 - z * z);
            mass += env.pdf(glm::vec3(float(r * std::cos(phi)), float(z), float(r * std::sin(phi))));
        }
    EXPECT_NEAR(mass * (2.0 / nz) * (2.0 * M_PI / nphi), 1.0, 0.005);
    // A constant environment: uniform over the sphere, integral 4 pi L.
    const EnvironmentMap c(glm::vec3(0.5f));
    EXPECT_NEAR(c.integral().x, 2.0f * kPi, 1e-5f);
    EXPECT_NEAR(c.pdf({0, 1, 0}), 1.0f / (4.0f * kPi), 1e-7f);
}

TEST(EnvironmentSampler, RejectsNonFiniteImages) {
    pm::Image img(4, 2);
    img.rgb[3] = NAN;
    EXPECT_THROW((void)EnvironmentMap(img, glm::vec3(1.0f), "nan"), pm::ImageError);
}

// Irradiance at an unoccluded upward point, E = integral of L max(cos, 0):
// variance per sample of uniform-sphere, cosine, environment-importance and
// MIS (one environment + one cosine sample, power heuristic; its variance is
// per pair, shown per sample as half) estimators.
TEST(EnvironmentSampler, ImportanceSamplingBeatsUniform) {
    struct Case {
        const char* name;
        EnvironmentMap env;
        double exact;
    };
    const pm::Image sun = sky_with_sun();
    const pm::Image patch = pm::test::patch_image(64, 32, 20, 24, 6, 9, 64.0f);
    std::vector<Case> cases;
    cases.push_back({"constant L=1", EnvironmentMap(glm::vec3(1.0f)), M_PI});
    cases.push_back({"sky + sun (0.05% of sphere)", EnvironmentMap(sun, glm::vec3(1.0f), "sky"), irradiance_up(sun)});
    cases.push_back({"one bright patch", EnvironmentMap(patch, glm::vec3(1.0f), "patch"), irradiance_up(patch)});

    const int n = 100'000;
    std::printf("\n| environment | uniform sphere | cosine | environment IS | MIS (env + cos) |\n|---|---|---|---|---|\n");
    for (const Case& c : cases) {
        const EnvironmentMap& env = c.env;
        auto run = [&](std::function<double(Rng&)> est, int per) {
            Rng rng(17, RngDomain::tests, 4);
            double s = 0.0, s2 = 0.0;
            for (int i = 0; i < n; ++i) {
                const double x = est(rng);
                s += x;
                s2 += x * x;
            }
            const double mean = s / n, var = std::max(0.0, s2 / n - mean * mean);
            EXPECT_NEAR(mean, c.exact, 4.0 * std::sqrt(var / n) + 1e-6 * c.exact) << c.name;
            return std::pair(mean, var * per); // variance per sample used
        };
        auto uniform = [&](Rng& r) {
            const glm::vec3 d = pm::detail::sample_sphere_rejection(r);
            return d.y > 0 ? double(mean3(env.radiance(d))) * d.y * 4.0 * M_PI : 0.0;
        };
        auto cosine = [&](Rng& r) {
            const glm::vec3 l = pm::detail::square_to_cosine_hemisphere({r.uniform(), r.uniform()});
            return double(mean3(env.radiance({l.x, l.z, l.y}))) * M_PI;
        };
        auto importance = [&](Rng& r) {
            const auto s = env.sample({r.uniform(), r.uniform()});
            return s.dir.y > 0 ? double(mean3(s.radiance)) * s.dir.y / s.pdf : 0.0;
        };
        auto mis = [&](Rng& r) {
            const auto s = env.sample({r.uniform(), r.uniform()});
            double e = 0.0;
            if (s.dir.y > 0)
                e += double(mean3(s.radiance)) * s.dir.y / s.pdf * pm::detail::power_heuristic(s.pdf, s.dir.y / kPi);
            const glm::vec3 l = pm::detail::square_to_cosine_hemisphere({r.uniform(), r.uniform()});
            const glm::vec3 d(l.x, l.z, l.y);
            e += double(mean3(env.radiance(d))) * M_PI * pm::detail::power_heuristic(l.z / kPi, env.pdf(d));
            return e;
        };
        const auto u = run(uniform, 1), co = run(cosine, 1), is = run(importance, 1), m = run(mis, 2);
        std::printf("| %s (E = %.4g) | %.4g | %.4g | %.4g | %.4g |\n", c.name, c.exact, u.second, co.second,
                    is.second, m.second);
        if (!env.is_constant()) {
            EXPECT_LT(is.second, 0.05 * u.second) << c.name;
            EXPECT_LT(m.second, 0.05 * u.second) << c.name;
        }
    }
}
