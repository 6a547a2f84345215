#pragma once
// Directional albedos of the glTF lobes, integrated numerically once at
// start-up (no copied data): they choose between the d / s / t events by their
// share of the reflected energy, and drive the Kulla-Conty compensation.
//
// With Schlick Fresnel F = F0 + (F90 - F0) x, x = (1 - wo.h)^5, the GGX lobe's
// albedo is linear in F0 and F90: A = F0 (E - Ex) + F90 Ex, where
//   E(mu, r)  = int D G2 / (4 mu_o mu_i) mu_i dwi        (Fresnel 1)
//   Ex(mu, r) = int x D G2 / (4 mu_o mu_i) mu_i dwi
// for roughness r (alpha = r^2), and their cosine-weighted hemispherical
// means (for the reciprocal base scaling and Kulla-Conty).

namespace pm::detail {

struct GgxAlbedo {
    float e;   // E(mu, r)
    float ex;  // Ex(mu, r)
};

// Bilinear in (mu, roughness), both in [0, 1].
GgxAlbedo ggx_albedo(float mu, float roughness);
// Cosine-weighted means over mu: 2 int E(mu) mu dmu and 2 int Ex(mu) mu dmu.
GgxAlbedo ggx_average_albedo(float roughness);

} // namespace pm::detail
