#include "gltf_tangents.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace pm::detail {

namespace {

// Any unit vector orthogonal to n.
glm::vec3 orthogonal(const glm::vec3& n) {
    const glm::vec3 a = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    return glm::normalize(glm::cross(a, n));
}

glm::vec3 project(const glm::vec3& v, const glm::vec3& n) { return v - n * glm::dot(n, v); }

struct Accumulator {
    glm::vec3 t{0.0f}, b{0.0f}, n_face{0.0f};
};

} // namespace

GeneratedTangents generate_tangents(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                    const std::vector<glm::vec2>& uv, std::vector<std::uint32_t>& indices) {
    const std::size_t n = std::min(positions.size(), uv.size());
    GeneratedTangents out;
    std::vector<Accumulator> acc(n);
    // Per vertex: the orientation (+1 / -1) its own slot holds, 0 while unknown,
    // and the index of its copy for the other orientation once split.
    std::vector<int> orientation(n, 0);
    std::vector<std::uint32_t> copy_of(n, 0xffffffffu);
    auto normal_at = [&](std::uint32_t i, const glm::vec3& fn) {
        return i < normals.size() && glm::dot(normals[i], normals[i]) > 0.0f ? normals[i] : glm::normalize(fn);
    };
    for (std::size_t f = 0; f + 2 < indices.size(); f += 3) {
        const std::uint32_t v[3] = {indices[f], indices[f + 1], indices[f + 2]};
        if (v[0] >= n || v[1] >= n || v[2] >= n) continue;
        const glm::vec3 e1 = positions[v[1]] - positions[v[0]], e2 = positions[v[2]] - positions[v[0]];
        const glm::vec2 d1 = uv[v[1]] - uv[v[0]], d2 = uv[v[2]] - uv[v[0]];
        const glm::vec3 fn = glm::cross(e1, e2);
        const float det = d1.x * d2.y - d2.x * d1.y;
        // Solve e1 = T d1.x + B d1.y, e2 = T d2.x + B d2.y: these are det T and det B,
        // made |det| T and |det| B so the orientation never flips T.
        glm::vec3 t_face = e1 * d2.y - e2 * d1.y;
        glm::vec3 b_face = e2 * d1.x - e1 * d2.x;
        if (det < 0.0f) t_face = -t_face, b_face = -b_face;
        // The triangle's orientation: whether its uv winding agrees with its winding in space.
        const int orient = det > 0.0f ? 1 : det < 0.0f ? -1 : 0;
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t i = v[c];
            const glm::vec3 a = positions[v[(c + 1) % 3]] - positions[i];
            const glm::vec3 b = positions[v[(c + 2) % 3]] - positions[i];
            const float la = glm::length(a), lb = glm::length(b);
            if (!(la > 0.0f && lb > 0.0f)) continue;
            // The slot of this corner: the vertex itself, or its copy for the other orientation.
            std::uint32_t slot = i;
            if (orient != 0) {
                if (orientation[i] == 0) orientation[i] = orient;
                else if (orientation[i] != orient) {
                    if (copy_of[i] == 0xffffffffu) {
                        copy_of[i] = std::uint32_t(positions.size() + out.copies.size());
                        out.copies.push_back(i);
                        acc.emplace_back();
                    }
                    slot = copy_of[i];
                    indices[f + std::size_t(c)] = slot;
                }
            }
            const float angle = std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0f, 1.0f));
            const glm::vec3 nv = normal_at(i, fn);
            const glm::vec3 tp = project(t_face, nv), bp = project(b_face, nv);
            const float lt = glm::length(tp), lbp = glm::length(bp);
            Accumulator& s = acc[slot < n ? slot : n + (slot - positions.size())];
            if (lt > 0.0f && std::isfinite(lt)) s.t += angle * tp / lt;
            if (lbp > 0.0f && std::isfinite(lbp)) s.b += angle * bp / lbp;
            s.n_face += angle * glm::normalize(fn);
        }
    }
    out.tangents.assign(positions.size() + out.copies.size(), glm::vec4(1, 0, 0, 1));
    for (std::size_t k = 0; k < acc.size(); ++k) {
        // Slot k: vertex k, or (past n) the copy of vertex copies[k - n].
        const std::size_t vertex = k < n ? k : out.copies[k - n];
        const std::size_t dst = k < n ? k : positions.size() + (k - n);
        const Accumulator& s = acc[k];
        glm::vec3 nv = vertex < normals.size() ? normals[vertex] : glm::vec3(0.0f);
        if (!(glm::dot(nv, nv) > 0.0f))
            nv = glm::dot(s.n_face, s.n_face) > 0.0f ? glm::normalize(s.n_face) : glm::vec3(0, 0, 1);
        glm::vec3 t = project(s.t, nv);
        const float lt = glm::length(t);
        t = lt > 1e-12f && std::isfinite(lt) ? t / lt : orthogonal(nv);
        // glTF: bitangent = cross(n, t) * w points "up" in the image, i.e. towards
        // decreasing v (uv (0,0) is the image's top-left corner), opposite dP/dv.
        const float sign = glm::dot(glm::cross(nv, t), s.b) > 0.0f ? -1.0f : 1.0f;
        out.tangents[dst] = glm::vec4(t, sign);
    }
    return out;
}

} // namespace pm::detail
