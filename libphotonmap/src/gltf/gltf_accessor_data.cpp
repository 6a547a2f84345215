// The data pass: accessor values against their declared bounds, sparse
// indices, and the rules of each use (indices in range, unit normals and
// quaternions, clamped colours, increasing keyframe times, inverse bind
// matrices, skinning influences).
#include "gltf_validation_context.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

namespace pm::detail::gltf {

namespace {

// Accessors without a bufferView hold zeros; past this count their values
// (and those of their sparse overrides) are not checked, so that a huge
// declared count costs nothing.
constexpr std::int64_t kMaxZeroAccessorCheck = std::int64_t(1) << 24;
constexpr int kMaxIssuesPerRule = 4;
constexpr double kUnitLengthVec3 = 0.00674;
constexpr double kUnitLengthVec4 = 0.00769;
constexpr double kUnitSumStep = 0.0039216;

double read_raw(const unsigned char* p, int type) {
    switch (type) {
    case kFloat: { float v; std::memcpy(&v, p, 4); return v; }
    case kUnsignedInt: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case kUnsignedShort: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case kShort: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case kUnsignedByte: return p[0];
    case kByte: return std::int8_t(p[0]);
    default: return 0.0;
    }
}

double normalize(double raw, int type) {
    switch (type) {
    case kUnsignedByte: return raw / 255.0;
    case kByte: return std::max(raw / 127.0, -1.0);
    case kUnsignedShort: return raw / 65535.0;
    case kShort: return std::max(raw / 32767.0, -1.0);
    default: return raw;
    }
}

// Random access to the values of an accessor whose layout was validated.
class Elements {
public:
    Elements(const Context& ctx, const AccessorInfo& a) : m_a(a) {
        m_csize = component_size(a.component_type);
        m_offsets.resize(std::size_t(a.components));
        const int rows = a.type == "MAT2" ? 2 : a.type == "MAT3" ? 3 : a.type == "MAT4" ? 4 : 0;
        for (int c = 0; c < a.components; ++c) {
            if (rows > 0) {
                const int column_bytes = (rows * m_csize + 3) / 4 * 4;
                m_offsets[std::size_t(c)] = std::size_t((c / rows) * column_bytes + (c % rows) * m_csize);
            } else {
                m_offsets[std::size_t(c)] = std::size_t(c * m_csize);
            }
        }
        if (!a.defined || !a.fits) return;
        if (a.buffer_view >= 0) {
            const BufferViewInfo& v = ctx.views[std::size_t(a.buffer_view)];
            const BufferInfo& b = ctx.buffers[std::size_t(v.buffer)];
            if (!v.fits || !b.has_data) return;
            m_base = b.data.data() + v.byte_offset + a.byte_offset;
            m_stride = v.byte_stride ? std::size_t(v.byte_stride) : a.element_size();
        } else {
            if (!a.sparse || a.count > kMaxZeroAccessorCheck) return; // zeros only: nothing to check
        }
        if (a.sparse) {
            const SparseInfo& s = *a.sparse;
            if (!s.fits) return;
            const BufferViewInfo& iv = ctx.views[std::size_t(s.indices_view)];
            const BufferViewInfo& vv = ctx.views[std::size_t(s.values_view)];
            const BufferInfo& ib = ctx.buffers[std::size_t(iv.buffer)];
            const BufferInfo& vb = ctx.buffers[std::size_t(vv.buffer)];
            if (!ib.has_data || !vb.has_data) return;
            const unsigned char* ip = ib.data.data() + iv.byte_offset + s.indices_offset;
            m_sparse_values = vb.data.data() + vv.byte_offset + s.values_offset;
            const int isize = component_size(s.indices_type);
            m_sparse.reserve(std::size_t(s.count));
            for (std::int64_t k = 0; k < s.count; ++k)
                m_sparse.emplace_back(std::uint64_t(read_raw(ip + k * isize, s.indices_type)), std::size_t(k));
            std::sort(m_sparse.begin(), m_sparse.end());
        }
        m_ok = true;
    }

    bool readable() const { return m_ok; }
    std::size_t count() const { return std::size_t(m_a.count); }
    int components() const { return m_a.components; }

    double raw(std::size_t i, int c) const {
        if (!m_sparse.empty()) {
            const auto it = std::lower_bound(m_sparse.begin(), m_sparse.end(), std::make_pair(std::uint64_t(i), std::size_t(0)));
            if (it != m_sparse.end() && it->first == i)
                return read_raw(m_sparse_values + it->second * m_a.element_size() + m_offsets[std::size_t(c)],
                                m_a.component_type);
        }
        if (!m_base) return 0.0;
        return read_raw(m_base + i * m_stride + m_offsets[std::size_t(c)], m_a.component_type);
    }
    double value(std::size_t i, int c) const {
        const double r = raw(i, c);
        return m_a.normalized ? normalize(r, m_a.component_type) : r;
    }

private:
    const AccessorInfo& m_a;
    bool m_ok = false;
    int m_csize = 0;
    const unsigned char* m_base = nullptr;
    std::size_t m_stride = 0;
    std::vector<std::size_t> m_offsets;
    std::vector<std::pair<std::uint64_t, std::size_t>> m_sparse; // (element index, position in values)
    const unsigned char* m_sparse_values = nullptr;
};

// Caps the number of issues one rule reports for one accessor; the message
// is only built for those reported (a broken accessor has millions).
struct Limited {
    Report& report;
    int left = kMaxIssuesPerRule;
    template <class MakeMessage>
    void error(const std::string& path, MakeMessage&& make) {
        if (left-- > 0) report.error(path, make());
    }
};

void check_sparse_indices(Context& ctx, std::size_t index, const AccessorInfo& a) {
    if (!a.sparse || !a.sparse->fits) return;
    const SparseInfo& s = *a.sparse;
    const BufferViewInfo& iv = ctx.views[std::size_t(s.indices_view)];
    const BufferInfo& ib = ctx.buffers[std::size_t(iv.buffer)];
    if (!ib.has_data) return;
    const unsigned char* ip = ib.data.data() + iv.byte_offset + s.indices_offset;
    const int isize = component_size(s.indices_type);
    const std::string path = child_path(child_path("accessors", index), "sparse");
    Limited issues{ctx.report};
    double last = -1.0;
    for (std::int64_t k = 0; k < s.count; ++k) {
        const double v = read_raw(ip + k * isize, s.indices_type);
        if (k > 0 && v <= last)
            issues.error(path, [&] { return "sparse index at position " + std::to_string(k) + " (" + format_number(v) +
                                   ") is not greater than the previous one (" + format_number(last) + ")"; });
        if (v >= double(a.count))
            issues.error(path, [&] { return "sparse index at position " + std::to_string(k) + " (" + format_number(v) +
                                   ") is not less than the accessor count " + std::to_string(a.count); });
        last = v;
    }
}

void check_values(Context& ctx, std::size_t index, const AccessorInfo& a, const Elements& e) {
    const std::string path = child_path("accessors", index);
    const int n = e.components();
    Limited invalid{ctx.report};
    std::vector<double> lo(std::size_t(n), INFINITY), hi(std::size_t(n), -INFINITY);
    std::vector<std::size_t> below(std::size_t(n), 0), above(std::size_t(n), 0);
    std::vector<double> dmin(static_cast<std::size_t>(n)), dmax(static_cast<std::size_t>(n));
    const bool is_float = a.component_type == kFloat;
    for (int c = 0; c < n; ++c) {
        // Declared float bounds are compared at single precision.
        if (a.has_min) dmin[std::size_t(c)] = is_float ? double(float(a.min[std::size_t(c)])) : a.min[std::size_t(c)];
        if (a.has_max) dmax[std::size_t(c)] = is_float ? double(float(a.max[std::size_t(c)])) : a.max[std::size_t(c)];
    }
    for (std::size_t i = 0; i < e.count(); ++i)
        for (int c = 0; c < n; ++c) {
            const double v = e.raw(i, c);
            if (is_float && !std::isfinite(v)) {
                invalid.error(path, [&] { return "element " + std::to_string(i * std::size_t(n) + std::size_t(c)) + " is " +
                                        format_number(v); });
                continue;
            }
            const std::size_t k = std::size_t(c);
            lo[k] = std::min(lo[k], v);
            hi[k] = std::max(hi[k], v);
            if (a.has_min && v < dmin[k]) ++below[k];
            if (a.has_max && v > dmax[k]) ++above[k];
        }
    for (int c = 0; c < n; ++c) {
        const std::size_t k = std::size_t(c);
        if (a.has_min && lo[k] <= hi[k]) {
            const std::string p = child_path(child_path(path, "min"), k);
            if (lo[k] != dmin[k])
                ctx.report.error(p, "declared minimum " + format_number(a.min[k]) + " does not match the actual minimum " +
                                        format_number(lo[k]));
            if (below[k] > 0)
                ctx.report.error(p, std::to_string(below[k]) + " element(s) less than the declared minimum " +
                                        format_number(a.min[k]));
        }
        if (a.has_max && lo[k] <= hi[k]) {
            const std::string p = child_path(child_path(path, "max"), k);
            if (hi[k] != dmax[k])
                ctx.report.error(p, "declared maximum " + format_number(a.max[k]) + " does not match the actual maximum " +
                                        format_number(hi[k]));
            if (above[k] > 0)
                ctx.report.error(p, std::to_string(above[k]) + " element(s) greater than the declared maximum " +
                                        format_number(a.max[k]));
        }
    }
}

void check_rule(Context& ctx, const DataCheck& check, const AccessorInfo& a, const Elements& e) {
    Limited issues{ctx.report};
    const std::size_t count = e.count();
    switch (check.rule) {
    case DataRule::indices: {
        const double restart = a.component_type == kUnsignedByte ? 255.0
                               : a.component_type == kUnsignedShort ? 65535.0
                                                                    : 4294967295.0;
        for (std::size_t i = 0; i < count; ++i) {
            const double v = e.raw(i, 0);
            if (v == restart)
                issues.error(check.path, [&] { return "index " + std::to_string(i) + " is the primitive restart value " +
                                             format_number(v); });
            else if (check.vertex_count > 0 && v >= double(check.vertex_count))
                issues.error(check.path, [&] { return "index " + std::to_string(i) + " has value " + format_number(v) +
                                             ", but there are only " + std::to_string(check.vertex_count) +
                                             " vertices"; });
        }
        break;
    }
    case DataRule::unit_vector:
    case DataRule::tangent: {
        for (std::size_t i = 0; i < count; ++i) {
            const double x = e.value(i, 0), y = e.value(i, 1), z = e.value(i, 2);
            const double len = std::sqrt(x * x + y * y + z * z);
            if (!(std::abs(len - 1.0) <= kUnitLengthVec3))
                issues.error(check.path, [&] { return "vector " + std::to_string(i) + " is not of unit length (" +
                                             format_number(len) + ")"; });
            if (check.rule == DataRule::tangent && e.components() == 4) {
                const double w = e.value(i, 3);
                if (w != 1.0 && w != -1.0)
                    issues.error(check.path, [&] { return "tangent " + std::to_string(i) + " has w = " + format_number(w) +
                                                 "; it must be 1 or -1"; });
            }
        }
        break;
    }
    case DataRule::color: {
        if (a.component_type != kFloat) break;
        for (std::size_t i = 0; i < count; ++i)
            for (int c = 0; c < e.components(); ++c) {
                const double v = e.raw(i, c);
                if (v < 0.0 || v > 1.0)
                    issues.error(check.path, [&] {
                        return "colour element " + std::to_string(i * std::size_t(e.components()) + std::size_t(c)) +
                               " is not clamped to 0..1: " + format_number(v);
                    });
            }
        break;
    }
    case DataRule::animation_input: {
        double last = 0.0;
        for (std::size_t i = 0; i < count; ++i) {
            const double v = e.raw(i, 0);
            if (v < 0.0) {
                issues.error(check.path,
                             [&] { return "keyframe time " + std::to_string(i) + " is negative: " + format_number(v); });
            } else if (i > 0 && v <= last) {
                issues.error(check.path, [&] {
                    return "keyframe time " + std::to_string(i) + " (" + format_number(v) +
                           ") is not greater than the previous one (" + format_number(last) + ")";
                });
            }
            last = v;
        }
        break;
    }
    case DataRule::rotation_output: {
        if (e.components() != 4) break;
        for (std::size_t i = check.cubic ? 1 : 0; i < count; i += check.cubic ? 3 : 1) {
            double len = 0.0;
            for (int c = 0; c < 4; ++c) len += e.value(i, c) * e.value(i, c);
            len = std::sqrt(len);
            if (!(std::abs(len - 1.0) <= kUnitLengthVec4))
                issues.error(check.path, [&] {
                    return "rotation keyframe value " + std::to_string(i) + " is not a unit quaternion (length " +
                           format_number(len) + ")";
                });
        }
        break;
    }
    case DataRule::inverse_bind_matrix: {
        if (e.components() != 16) break;
        for (std::size_t i = 0; i < count; ++i)
            for (int c : {3, 7, 11, 15}) {
                const double v = e.raw(i, c);
                if (std::abs(v - (c == 15 ? 1.0 : 0.0)) > 1e-5)
                    issues.error(check.path, [&] { return "matrix " + std::to_string(i) + " component " + std::to_string(c) +
                                                 " is " + format_number(v) + "; the last row must be (0, 0, 0, 1)"; });
            }
        break;
    }
    }
}

// JOINTS_n/WEIGHTS_n of every skinned primitive, vertex by vertex.
void check_influences(Context& ctx) {
    // The smallest skin a mesh is used with limits its joint indices.
    std::map<std::int64_t, std::pair<std::int64_t, std::int64_t>> limit; // mesh -> (joints, skin)
    for (std::size_t n = 0; n < ctx.size("nodes"); ++n) {
        const Json* node = ctx.item("nodes", n);
        if (!node) continue;
        const auto mesh = node->find("mesh"), skin = node->find("skin");
        if (mesh == node->end() || skin == node->end() || !is_integer(*mesh) || !is_integer(*skin)) continue;
        const Json* s = as_integer(*skin) >= 0 ? ctx.item("skins", std::size_t(as_integer(*skin))) : nullptr;
        if (!s || !s->contains("joints") || !(*s)["joints"].is_array()) continue;
        const std::int64_t joints = std::int64_t((*s)["joints"].size());
        auto [it, fresh] = limit.emplace(as_integer(*mesh), std::make_pair(joints, as_integer(*skin)));
        if (!fresh && joints < it->second.first) it->second = {joints, as_integer(*skin)};
    }
    for (const PrimitiveInfo& p : ctx.primitives) {
        const auto lim = limit.find(std::int64_t(p.mesh));
        if (lim == limit.end() || lim->second.first < 1 || p.joints.empty() || p.joints.size() != p.weights.size())
            continue;
        std::vector<Elements> joints, weights;
        bool ok = true;
        for (std::size_t s = 0; s < p.joints.size() && ok; ++s) {
            if (p.joints[s] < 0 || p.weights[s] < 0) { ok = false; break; }
            const AccessorInfo& ja = ctx.accessors[std::size_t(p.joints[s])];
            const AccessorInfo& wa = ctx.accessors[std::size_t(p.weights[s])];
            if (ja.count != p.vertex_count || wa.count != p.vertex_count || ja.components != 4 || wa.components != 4) {
                ok = false;
                break;
            }
            joints.emplace_back(ctx, ja);
            weights.emplace_back(ctx, wa);
            if (!joints.back().readable() || !weights.back().readable()) ok = false;
        }
        if (!ok) continue;
        const std::string ap = child_path(p.path, "attributes");
        const std::int64_t max_joint = lim->second.first - 1;
        Limited issues{ctx.report};
        std::vector<std::string> joint_paths, weight_paths;
        for (std::size_t s = 0; s < joints.size(); ++s) {
            joint_paths.push_back(child_path(ap, "JOINTS_" + std::to_string(s)));
            weight_paths.push_back(child_path(ap, "WEIGHTS_" + std::to_string(s)));
        }
        std::set<double> used;
        for (std::size_t v = 0; v < std::size_t(p.vertex_count); ++v) {
            used.clear();
            float sum = 0.0f;
            for (std::size_t s = 0; s < joints.size(); ++s)
                for (int c = 0; c < 4; ++c) {
                    const double j = joints[s].raw(v, c);
                    const double w = weights[s].value(v, c);
                    const std::string& jp = joint_paths[s];
                    const std::string& wp = weight_paths[s];
                    if (j > double(max_joint)) {
                        issues.error(jp, [&] { return "vertex " + std::to_string(v) + " uses joint " + format_number(j) +
                                             ", but skin " + std::to_string(lim->second.second) + " has only " +
                                             std::to_string(max_joint + 1) + " joints"; });
                        continue;
                    }
                    if (w == 0.0) continue;
                    const bool unique = used.insert(j).second;
                    if (!unique)
                        issues.error(jp, [&] {
                            return "vertex " + std::to_string(v) + " uses joint " + format_number(j) + " twice";
                        });
                    if (w < 0.0)
                        issues.error(wp, [&] {
                            return "vertex " + std::to_string(v) + " has negative weight " + format_number(w);
                        });
                    else if (unique)
                        sum = float(sum + float(w));
                }
            const double threshold = kUnitSumStep * double(((used.size() + 1) >> 1) - (used.empty() ? 0 : 1));
            if (!used.empty() && std::abs(double(sum) - 1.0) > threshold + 1e-7)
                issues.error(child_path(ap, "WEIGHTS_0"), [&] { return "weights of vertex " + std::to_string(v) +
                                                               " sum to " + format_number(sum) + ", not 1"; });
        }
    }
}

} // namespace

void check_accessor_data(Context& ctx) {
    std::vector<std::optional<Elements>> elements(ctx.accessors.size());
    auto elements_of = [&](std::size_t i) -> const Elements* {
        const AccessorInfo& a = ctx.accessors[i];
        if (!a.defined || !a.fits) return nullptr;
        if (!elements[i]) elements[i].emplace(ctx, a);
        return elements[i]->readable() ? &*elements[i] : nullptr;
    };
    for (std::size_t i = 0; i < ctx.accessors.size(); ++i) {
        const AccessorInfo& a = ctx.accessors[i];
        if (!a.defined) continue;
        check_sparse_indices(ctx, i, a);
        if (const Elements* e = elements_of(i)) check_values(ctx, i, a, *e);
    }
    for (const DataCheck& check : ctx.data_checks) {
        if (check.accessor < 0 || std::size_t(check.accessor) >= ctx.accessors.size()) continue;
        if (const Elements* e = elements_of(std::size_t(check.accessor)))
            check_rule(ctx, check, ctx.accessors[std::size_t(check.accessor)], *e);
    }
    check_influences(ctx);
}

} // namespace pm::detail::gltf
