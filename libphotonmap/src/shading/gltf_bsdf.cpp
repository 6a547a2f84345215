#include "gltf_bsdf.hpp"

#include "fresnel.hpp"
#include "ggx.hpp"
#include "ggx_albedo.hpp"
#include "../sampling/warps.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <algorithm>
#include <cmath>

namespace pm::detail {

namespace {

constexpr float kMinCos = 1e-4f;

float max3(const glm::vec3& v) { return std::max(v.x, std::max(v.y, v.z)); }
float pow5(float x) { return (x * x) * (x * x) * x; }

} // namespace

float relative_ior(const ShadingParams& p, const Surface& surf) {
    if (p.thin_walled) return p.ior;
    return surf.front ? p.ior : 1.0f / p.ior;
}

GltfBsdf::GltfBsdf(const Surface& s, const glm::vec3& dir, const BsdfOptions& options)
    : m_p(s.params), m_frame(s.ns_facing()), m_ng(s.ng_facing()), m_wo_world(-dir), m_thin(s.params.thin_walled),
      m_front(s.front) {
    m_wo = m_frame.to_local(m_wo_world);
    if (m_wo.z < kMinCos) { // the interpolated normal turns away from the viewer: shade with the true one
        m_frame = Frame3(m_ng);
        m_wo = m_frame.to_local(m_wo_world);
    }
    m_wo.z = std::max(m_wo.z, kMinCos);
    const float mu = std::min(m_wo.z, 1.0f);

    const ShadingParams& p = m_p;
    const float metal = p.metallic, w = p.specular_factor;
    const float r = (p.ior - 1.0f) / (p.ior + 1.0f);
    const glm::vec3 f0d = glm::min(glm::vec3(r * r) * p.specular_color, glm::vec3(1.0f));
    m_f0_max = max3(f0d);
    m_kd = (1.0f - metal) * (1.0f - p.transmission);
    m_kt = (1.0f - metal) * p.transmission;
    m_f0 = metal * p.base_color + (1.0f - metal) * w * f0d;
    m_f90 = metal + (1.0f - metal) * w;
    m_rough = p.roughness;
    m_alpha = std::max(p.roughness * p.roughness, 1e-4f);
    m_glossy = p.roughness >= kSmoothRoughness && !(m_kt > 0.0f);
    m_ms = options.multiple_scattering && m_glossy;

    // Reciprocal base scaling (see the header).
    if (m_kd > 0.0f && w > 0.0f) {
        float avg;
        if (m_glossy) {
            const GgxAlbedo a = ggx_average_albedo(m_rough);
            avg = w * (m_f0_max * (a.e - a.ex) + a.ex);
        } else {
            avg = w * (m_f0_max + (1.0f - m_f0_max) / 21.0f); // 2 int (1 - mu)^5 mu dmu = 1/21
        }
        m_base_o = 1.0f - layer_albedo(mu);
        m_base_norm = avg < 1.0f - 1e-5f ? 1.0f / (1.0f - avg) : 0.0f;
    } else {
        m_base_o = 1.0f;
        m_base_norm = 1.0f;
    }
    if (m_kd > 0.0f) m_albedo.d = m_kd * p.base_color * m_base_o;

    if (m_glossy) {
        const GgxAlbedo a = ggx_albedo(mu, m_rough);
        m_albedo.s = m_f0 * (a.e - a.ex) + m_f90 * a.ex;
        if (m_ms) {
            const float e_avg = ggx_average_albedo(m_rough).e;
            const glm::vec3 f_avg = m_f0 + (m_f90 - m_f0) / 21.0f;
            const glm::vec3 f_ms = f_avg * f_avg * e_avg / (1.0f - f_avg * (1.0f - e_avg));
            m_ms_o = std::max(0.0f, 1.0f - a.e);
            m_ms_scale = e_avg < 1.0f - 1e-5f ? f_ms / (kPi * (1.0f - e_avg)) : glm::vec3(0.0f);
            const glm::vec3 ms_albedo = f_ms * m_ms_o;
            const float single = max3(m_albedo.s), multi = max3(ms_albedo);
            m_ms_share = single + multi > 0.0f ? multi / (single + multi) : 0.0f;
            m_albedo.s += ms_albedo;
        }
    } else {
        // Smooth: the metal and the opaque base's layer by Schlick at the viewing
        // angle (as the diffuse scaling). The transmissive base's layer by exact
        // dielectric Fresnel, which Schlick approximates: it is reciprocal across
        // the interface and has total internal reflection, where Schlick
        // misses 2-3 % of the reflectance at 50-75 degrees (the glass's caustic).
        // specularColor scales it as it scales F0.
        const glm::vec3 metal_f = metal * (p.base_color + (1.0f - p.base_color) * pow5(1.0f - mu));
        const glm::vec3 fr = f0d + (1.0f - f0d) * pow5(1.0f - mu);
        glm::vec3 fr_t(0.0f);
        bool tir = false;
        if (m_kt > 0.0f) {
            const float eta = m_thin ? p.ior : (m_front ? p.ior : 1.0f / p.ior);
            const float exact = fresnel_dielectric(mu, eta);
            tir = exact >= 1.0f;
            fr_t = r * r > 0.0f ? glm::min(glm::vec3(exact) * (f0d / (r * r)), glm::vec3(1.0f)) : glm::vec3(exact);
            if (tir) fr_t = glm::vec3(1.0f);
        }
        // A thin wall reflects at both faces: R + T^2 R / (1 - R^2) = 2R / (1 + R).
        if (m_thin) fr_t = 2.0f * fr_t / (1.0f + fr_t);
        m_mirror = metal_f + (1.0f - metal) * w * ((1.0f - p.transmission) * fr + p.transmission * fr_t);
        m_trans = m_kt * p.base_color * (1.0f - w * max3(fr_t));
        if (tir) { // nothing can leave: the btdf's share reflects too
            m_mirror += m_trans;
            m_trans = glm::vec3(0.0f);
        }
        m_albedo.s = m_mirror;
        m_albedo.t = m_trans;
    }
}

bool GltfBsdf::has_diffuse() const { return max3(m_albedo.d) > 0.0f; }
bool GltfBsdf::has_specular() const { return max3(m_albedo.s) > 0.0f; }
bool GltfBsdf::has_transmission() const { return max3(m_albedo.t) > 0.0f; }

float GltfBsdf::layer_albedo(float mu) const {
    const float w = m_p.specular_factor;
    if (!(w > 0.0f)) return 0.0f;
    if (!m_glossy) return w * (m_f0_max + (1.0f - m_f0_max) * pow5(1.0f - mu));
    const GgxAlbedo a = ggx_albedo(mu, m_rough);
    return w * (m_f0_max * (a.e - a.ex) + a.ex);
}

glm::vec3 GltfBsdf::fresnel(float cos_h) const {
    return m_f0 + (m_f90 - m_f0) * pow5(1.0f - std::clamp(cos_h, 0.0f, 1.0f));
}

glm::vec3 GltfBsdf::eval_diffuse(const glm::vec3& wi_world) const {
    if (!(m_kd > 0.0f)) return glm::vec3(0.0f);
    const float mu_i = glm::dot(wi_world, m_frame.n);
    if (mu_i <= 0.0f) return glm::vec3(0.0f);
    const float base = m_base_o * (1.0f - layer_albedo(std::min(mu_i, 1.0f))) * m_base_norm;
    return m_kd * m_p.base_color * (base * mu_i / kPi);
}

glm::vec3 GltfBsdf::eval_glossy(const glm::vec3& wi_world) const {
    if (!m_glossy) return glm::vec3(0.0f);
    const glm::vec3 wi = m_frame.to_local(wi_world);
    if (wi.z <= 0.0f) return glm::vec3(0.0f);
    const glm::vec3 h = glm::normalize(m_wo + wi);
    // f cos_i = F D G2 / (4 cos_o cos_i) cos_i
    glm::vec3 f = fresnel(glm::dot(m_wo, h)) * (ggx_d(h, m_alpha) * ggx_g2(m_wo, wi, m_alpha) / (4.0f * m_wo.z));
    if (m_ms) {
        const float e_i = ggx_albedo(std::min(wi.z, 1.0f), m_rough).e;
        f += m_ms_scale * (m_ms_o * std::max(0.0f, 1.0f - e_i) * wi.z);
    }
    return f;
}

float GltfBsdf::pdf_glossy(const glm::vec3& wi_world) const {
    if (!m_glossy) return 0.0f;
    const glm::vec3 wi = m_frame.to_local(wi_world);
    if (wi.z <= 0.0f) return 0.0f;
    const float single = ggx_reflection_pdf(m_wo, wi, m_alpha);
    if (!m_ms) return single;
    return (1.0f - m_ms_share) * single + m_ms_share * wi.z / kPi;
}

BsdfSample GltfBsdf::sample_diffuse(glm::vec2 u) const {
    BsdfSample out;
    glm::vec3 wi = m_frame.to_world(square_to_cosine_hemisphere(u));
    // Keep it above the geometric surface, where the shading normal tilts away.
    if (glm::dot(wi, m_ng) <= 0.0f) wi = reflect(wi, m_ng);
    out.wi = glm::normalize(wi);
    const float mu_i = std::clamp(glm::dot(out.wi, m_frame.n), 0.0f, 1.0f);
    out.pdf = mu_i / kPi;
    const float base = m_base_o * (1.0f - layer_albedo(mu_i)) * m_base_norm;
    out.weight = m_kd * m_p.base_color * base;
    out.ok = m_kd > 0.0f;
    return out;
}

BsdfSample GltfBsdf::sample_specular(glm::vec2 u, float u_lobe) const {
    BsdfSample out;
    if (!m_glossy) {
        out.wi = glm::normalize(m_frame.to_world(glm::vec3(-m_wo.x, -m_wo.y, m_wo.z)));
        if (glm::dot(out.wi, m_ng) <= 0.0f) out.wi = glm::normalize(reflect(-m_wo_world, m_ng));
        out.weight = m_mirror;
        out.ok = true;
        return out;
    }
    glm::vec3 wi;
    if (m_ms && u_lobe < m_ms_share) {
        wi = square_to_cosine_hemisphere(u);
    } else {
        glm::vec3 h;
        if (!(ggx_sample_reflection(m_wo, m_alpha, u, wi, &h) > 0.0f)) return out;
    }
    out.wi = glm::normalize(m_frame.to_world(wi));
    if (glm::dot(out.wi, m_ng) <= 0.0f) return out; // would leave through the surface
    out.pdf = pdf_glossy(out.wi);
    if (!(out.pdf > 0.0f)) return out;
    out.weight = eval_glossy(out.wi) / out.pdf;
    out.ok = true;
    return out;
}

BsdfSample GltfBsdf::sample_transmission() const {
    BsdfSample out;
    const glm::vec3 dir = -m_wo_world;
    if (m_thin) {
        out.wi = dir;
    } else {
        const float eta = m_front ? m_p.ior : 1.0f / m_p.ior;
        if (!refract(dir, m_frame.n, eta, out.wi)) return out;
    }
    out.weight = m_trans;
    out.ok = max3(m_trans) > 0.0f;
    return out;
}

} // namespace pm::detail
