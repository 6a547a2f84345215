#include "gltf_validation_context.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace pm::detail::gltf {

namespace {

constexpr std::size_t kMaxWarnings = 64;
constexpr std::size_t kMaxErrors = 256;

bool is_identifier(std::string_view key) {
    if (key.empty() || !(std::isalpha((unsigned char)key[0]) || key[0] == '_')) return false;
    return std::all_of(key.begin(), key.end(), [](char c) { return std::isalnum((unsigned char)c) || c == '_'; });
}

const char* json_type_name(const Json& v) {
    switch (v.type()) {
    case Json::value_t::object: return "object";
    case Json::value_t::array: return "array";
    case Json::value_t::string: return "string";
    case Json::value_t::boolean: return "boolean";
    case Json::value_t::null: return "null";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "number";
    default: return "value";
    }
}

// Where each known extension may appear. Extensions not listed here are not
// checked for placement (the validator cannot know them either).
const std::map<std::string, std::vector<Kind>, std::less<>>& extension_places() {
    static const std::map<std::string, std::vector<Kind>, std::less<>> places = {
        {"KHR_lights_punctual", {Kind::root, Kind::node}},
        {"KHR_materials_anisotropy", {Kind::material}},
        {"KHR_materials_clearcoat", {Kind::material}},
        {"KHR_materials_dispersion", {Kind::material}},
        {"KHR_materials_emissive_strength", {Kind::material}},
        {"KHR_materials_ior", {Kind::material}},
        {"KHR_materials_iridescence", {Kind::material}},
        {"KHR_materials_pbrSpecularGlossiness", {Kind::material}},
        {"KHR_materials_sheen", {Kind::material}},
        {"KHR_materials_specular", {Kind::material}},
        {"KHR_materials_transmission", {Kind::material}},
        {"KHR_materials_unlit", {Kind::material}},
        {"KHR_materials_volume", {Kind::material}},
        {"KHR_materials_variants", {Kind::root, Kind::primitive}},
        {"KHR_texture_transform", {Kind::texture_info}},
        {"KHR_texture_basisu", {Kind::texture}},
        {"EXT_texture_webp", {Kind::texture}},
        {"EXT_texture_avif", {Kind::texture}},
        {"KHR_mesh_quantization", {}},
        {"KHR_animation_pointer", {Kind::animation_target}},
        {"KHR_node_visibility", {Kind::node}},
        {"KHR_draco_mesh_compression", {Kind::primitive}},
        {"EXT_mesh_gpu_instancing", {Kind::node}},
        {"EXT_meshopt_compression", {Kind::buffer, Kind::buffer_view}},
    };
    return places;
}

} // namespace

std::string child_path(const std::string& parent, std::string_view key) {
    std::string out = parent;
    if (is_identifier(key)) {
        if (!out.empty()) out += '.';
        out += key;
        return out;
    }
    out += "[\"";
    for (char c : key) {
        if (c == '"' || c == '\\') out += '\\';
        if ((unsigned char)c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", unsigned((unsigned char)c));
            out += buf;
        } else {
            out += c;
        }
    }
    out += "\"]";
    return out;
}

std::string child_path(const std::string& parent, std::size_t index) {
    return parent + "[" + std::to_string(index) + "]";
}

std::string format_number(double v) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
    char buf[64];
    for (int precision = 6; precision <= 17; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

std::string describe(const Json& v) {
    std::string text;
    try {
        text = v.dump(-1, ' ', false, Json::error_handler_t::replace);
    } catch (...) {
        text = json_type_name(v);
    }
    if (text.size() > 60) text = text.substr(0, 57) + "...";
    return text;
}

void Report::error(const std::string& path, std::string message) {
    if (m_errors.size() >= kMaxErrors) {
        ++m_dropped_errors;
        return;
    }
    m_errors.push_back({path, std::move(message)});
}

void Report::warning(const std::string& path, std::string message) {
    if (m_warnings.size() >= kMaxWarnings) {
        ++m_dropped;
        return;
    }
    m_warnings.push_back({path, std::move(message)});
}

int component_size(int component_type) {
    switch (component_type) {
    case kByte:
    case kUnsignedByte: return 1;
    case kShort:
    case kUnsignedShort: return 2;
    case kUnsignedInt:
    case kFloat: return 4;
    default: return 0;
    }
}

int component_count(std::string_view type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    if (type == "MAT2") return 4;
    if (type == "MAT3") return 9;
    if (type == "MAT4") return 16;
    return 0;
}

std::string component_type_name(int component_type) {
    switch (component_type) {
    case kByte: return "BYTE";
    case kUnsignedByte: return "UNSIGNED_BYTE";
    case kShort: return "SHORT";
    case kUnsignedShort: return "UNSIGNED_SHORT";
    case kUnsignedInt: return "UNSIGNED_INT";
    case kFloat: return "FLOAT";
    default: return std::to_string(component_type);
    }
}

std::string AccessorInfo::format() const { return "{" + type + ", " + component_type_name(component_type) + "}"; }

std::size_t AccessorInfo::element_size() const {
    const std::size_t c = std::size_t(component_size(component_type));
    // Matrix columns start on 4-byte boundaries.
    if (type == "MAT2" && c == 1) return 8;
    if (type == "MAT3" && c == 1) return 12;
    if (type == "MAT3" && c == 2) return 24;
    return c * std::size_t(components);
}

std::size_t AccessorInfo::last_element_size() const {
    const std::size_t c = std::size_t(component_size(component_type));
    if (type == "MAT2" && c == 1) return 4 + 2;
    if (type == "MAT3" && c == 1) return 8 + 3;
    if (type == "MAT3" && c == 2) return 16 + 6;
    return element_size();
}

bool Range::contains(double v) const {
    if (std::isnan(v)) return false;
    if (lo_exclusive ? !(v > lo) : !(v >= lo)) return false;
    if (hi_exclusive ? !(v < hi) : !(v <= hi)) return false;
    return true;
}

bool is_integer(const Json& v) {
    if (v.is_number_integer()) return true;
    if (!v.is_number_float()) return false;
    const double d = v.get<double>();
    return std::isfinite(d) && std::floor(d) == d && std::abs(d) <= 9007199254740992.0;
}

std::int64_t as_integer(const Json& v) {
    if (v.is_number_unsigned()) {
        const auto u = v.get<std::uint64_t>();
        return u > std::uint64_t(std::numeric_limits<std::int64_t>::max()) ? std::numeric_limits<std::int64_t>::max()
                                                                          : std::int64_t(u);
    }
    if (v.is_number_integer()) return v.get<std::int64_t>();
    return std::int64_t(v.get<double>());
}

// ---- Context ----------------------------------------------------------------

std::size_t Context::size(std::string_view collection) const {
    if (!root || !root->is_object()) return 0;
    const Json* arr = nullptr;
    auto member = [](const Json& o, std::string_view key) -> const Json* {
        if (!o.is_object()) return nullptr;
        const auto it = o.find(key);
        return it == o.end() ? nullptr : &*it;
    };
    const std::size_t dot = collection.find('.');
    if (dot == std::string_view::npos) {
        arr = member(*root, collection);
    } else if (const Json* exts = member(*root, "extensions")) {
        if (const Json* ext = member(*exts, collection.substr(0, dot))) arr = member(*ext, collection.substr(dot + 1));
    }
    return arr && arr->is_array() ? arr->size() : 0;
}

const Json* Context::item(std::string_view collection, std::size_t i) const {
    if (!root || !root->is_object()) return nullptr;
    const auto it = root->find(collection);
    if (it == root->end() || !it->is_array() || i >= it->size()) return nullptr;
    const Json& v = (*it)[i];
    return v.is_object() ? &v : nullptr;
}

void Context::use_view(std::int64_t view, ViewUsage usage, const std::string& path) {
    if (view < 0 || std::size_t(view) >= views.size()) return;
    BufferViewInfo& v = views[std::size_t(view)];
    if (v.usage == ViewUsage::none) {
        v.usage = usage;
        v.usage_path = path;
        return;
    }
    if (v.usage == usage) return;
    auto name = [](ViewUsage u) {
        switch (u) {
        case ViewUsage::vertex: return "vertex data";
        case ViewUsage::index: return "index data";
        case ViewUsage::other: return "non-vertex data";
        default: return "nothing";
        }
    };
    report.error(path, std::string("bufferView ") + std::to_string(view) + " is used as " + name(usage) +
                           " but was already used as " + name(v.usage) +
                           (v.usage_path.empty() ? std::string(" (by its target)") : " by " + v.usage_path));
}

// ---- ObjectReader -----------------------------------------------------------

const Json* ObjectReader::find(std::string_view key) const {
    const auto it = m_obj.find(key);
    return it == m_obj.end() ? nullptr : &*it;
}

void ObjectReader::known_members(std::initializer_list<std::string_view> known) const {
    for (auto it = m_obj.begin(); it != m_obj.end(); ++it) {
        const std::string& key = it.key();
        if (key == "extensions" || key == "extras") continue;
        if (std::find(known.begin(), known.end(), key) == known.end())
            m_ctx.report.warning(at(key), "unexpected property");
    }
}

void ObjectReader::extensions(Kind kind) const {
    const Json* ext = find("extensions");
    if (!ext) return;
    const std::string path = at("extensions");
    if (!ext->is_object()) {
        m_ctx.report.error(path, "must be an object, found " + describe(*ext));
        return;
    }
    for (auto it = ext->begin(); it != ext->end(); ++it) {
        const std::string p = child_path(path, it.key());
        if (!it->is_object()) {
            m_ctx.report.error(p, "extension must be an object, found " + describe(*it));
            continue;
        }
        if (!m_ctx.uses(it.key())) {
            m_ctx.report.error(p, "extension " + it.key() + " is not declared in extensionsUsed");
            continue;
        }
        const auto& places = extension_places();
        const auto place = places.find(it.key());
        if (place != places.end() && std::find(place->second.begin(), place->second.end(), kind) == place->second.end())
            m_ctx.report.error(p, "extension " + it.key() + " is not allowed on this object");
    }
}

bool ObjectReader::require(std::string_view key) const {
    if (find(key)) return true;
    m_ctx.report.error(at(key), "required property '" + std::string(key) + "' is missing");
    return false;
}

std::optional<std::int64_t> ObjectReader::integer(std::string_view key, bool required, Range range) const {
    const Json* v = find(key);
    if (!v) {
        if (required) require(key);
        return std::nullopt;
    }
    if (!is_integer(*v)) {
        m_ctx.report.error(at(key), "must be an integer, found " + describe(*v));
        return std::nullopt;
    }
    const std::int64_t i = as_integer(*v);
    if (!range.contains(double(i))) {
        m_ctx.report.error(at(key), "value " + std::to_string(i) + " is out of range");
        return std::nullopt;
    }
    return i;
}

std::optional<double> ObjectReader::number(std::string_view key, bool required, Range range) const {
    const Json* v = find(key);
    if (!v) {
        if (required) require(key);
        return std::nullopt;
    }
    if (!v->is_number()) {
        m_ctx.report.error(at(key), "must be a number, found " + describe(*v));
        return std::nullopt;
    }
    const double d = v->get<double>();
    if (!std::isfinite(d) || !range.contains(d)) {
        m_ctx.report.error(at(key), "value " + format_number(d) + " is out of range");
        return std::nullopt;
    }
    return d;
}

std::optional<std::string> ObjectReader::string(std::string_view key, bool required) const {
    const Json* v = find(key);
    if (!v) {
        if (required) require(key);
        return std::nullopt;
    }
    if (!v->is_string()) {
        m_ctx.report.error(at(key), "must be a string, found " + describe(*v));
        return std::nullopt;
    }
    return v->get<std::string>();
}

std::optional<bool> ObjectReader::boolean(std::string_view key) const {
    const Json* v = find(key);
    if (!v) return std::nullopt;
    if (!v->is_boolean()) {
        m_ctx.report.error(at(key), "must be a boolean, found " + describe(*v));
        return std::nullopt;
    }
    return v->get<bool>();
}

std::optional<std::int64_t> ObjectReader::index(std::string_view key, std::string_view collection,
                                                bool required) const {
    const Json* v = find(key);
    if (!v) {
        if (required) require(key);
        return std::nullopt;
    }
    if (!is_integer(*v) || as_integer(*v) < 0) {
        m_ctx.report.error(at(key), "index must be a non-negative integer, found " + describe(*v));
        return std::nullopt;
    }
    const std::int64_t i = as_integer(*v);
    const std::size_t n = m_ctx.size(collection);
    if (std::uint64_t(i) >= n) {
        m_ctx.report.error(at(key), "unresolved reference: " + std::string(collection) + "[" + std::to_string(i) +
                                        "] does not exist (" + std::to_string(n) + " defined)");
        return std::nullopt;
    }
    return i;
}

const Json* ObjectReader::object(std::string_view key, bool required) const {
    const Json* v = find(key);
    if (!v) {
        if (required) require(key);
        return nullptr;
    }
    if (!v->is_object()) {
        m_ctx.report.error(at(key), "must be an object, found " + describe(*v));
        return nullptr;
    }
    return v;
}

const Json* ObjectReader::array(std::string_view key, bool required, std::size_t min_items) const {
    const Json* v = find(key);
    if (!v) {
        if (required) require(key);
        return nullptr;
    }
    if (!v->is_array()) {
        m_ctx.report.error(at(key), "must be an array, found " + describe(*v));
        return nullptr;
    }
    if (v->size() < min_items) {
        m_ctx.report.error(at(key), v->empty() ? std::string("must not be empty")
                                               : "must have at least " + std::to_string(min_items) + " elements");
        return nullptr;
    }
    return v;
}

std::optional<std::vector<double>> ObjectReader::numbers(std::string_view key, bool required,
                                                         std::initializer_list<std::size_t> lengths,
                                                         Range range) const {
    const Json* arr = array(key, required);
    if (!arr) return std::nullopt;
    const std::string p = at(key);
    if (lengths.size() > 0 && std::find(lengths.begin(), lengths.end(), arr->size()) == lengths.end()) {
        std::string valid;
        for (std::size_t n : lengths) valid += (valid.empty() ? "" : " or ") + std::to_string(n);
        m_ctx.report.error(p, "array has " + std::to_string(arr->size()) + " elements, expected " + valid);
        return std::nullopt;
    }
    std::vector<double> out;
    out.reserve(arr->size());
    bool ok = true;
    for (std::size_t i = 0; i < arr->size(); ++i) {
        const Json& e = (*arr)[i];
        if (!e.is_number()) {
            m_ctx.report.error(child_path(p, i), "must be a number, found " + describe(e));
            ok = false;
            continue;
        }
        const double d = e.get<double>();
        if (!std::isfinite(d) || !range.contains(d)) {
            m_ctx.report.error(child_path(p, i), "value " + format_number(d) + " is out of range");
            ok = false;
        }
        out.push_back(d);
    }
    if (!ok) return std::nullopt;
    return out;
}

std::optional<std::vector<std::int64_t>> ObjectReader::indices(std::string_view key, std::string_view collection,
                                                               bool required, std::vector<std::size_t>* positions) const {
    const Json* arr = array(key, required);
    if (!arr) return std::nullopt;
    const std::string p = at(key);
    const std::size_t n = m_ctx.size(collection);
    std::vector<std::int64_t> out;
    std::set<std::int64_t> seen;
    for (std::size_t i = 0; i < arr->size(); ++i) {
        const Json& e = (*arr)[i];
        const std::string ep = child_path(p, i);
        if (!is_integer(e) || as_integer(e) < 0) {
            m_ctx.report.error(ep, "index must be a non-negative integer, found " + describe(e));
            continue;
        }
        const std::int64_t v = as_integer(e);
        if (!seen.insert(v).second) {
            m_ctx.report.error(ep, "duplicate element " + std::to_string(v));
            continue;
        }
        if (std::uint64_t(v) >= n) {
            m_ctx.report.error(ep, "unresolved reference: " + std::string(collection) + "[" + std::to_string(v) +
                                       "] does not exist (" + std::to_string(n) + " defined)");
            continue;
        }
        out.push_back(v);
        if (positions) positions->push_back(i);
    }
    return out;
}

std::optional<std::string> ObjectReader::enumeration(std::string_view key, bool required,
                                                     std::initializer_list<std::string_view> values) const {
    auto s = string(key, required);
    if (s && std::find(values.begin(), values.end(), *s) == values.end()) {
        m_ctx.report.warning(at(key), "unknown value '" + *s + "'");
    }
    return s;
}

std::optional<std::int64_t> ObjectReader::int_enumeration(std::string_view key, bool required,
                                                          std::initializer_list<std::int64_t> values,
                                                          bool strict) const {
    auto v = integer(key, required);
    if (v && std::find(values.begin(), values.end(), *v) == values.end()) {
        std::string valid;
        for (auto x : values) valid += (valid.empty() ? "" : ", ") + std::to_string(x);
        const std::string msg = "invalid value " + std::to_string(*v) + " (valid: " + valid + ")";
        if (strict) {
            m_ctx.report.error(at(key), msg);
            return std::nullopt;
        }
        m_ctx.report.warning(at(key), msg);
    }
    return v;
}

void ObjectReader::texture_info(std::string_view key, std::initializer_list<std::string_view> extra_members) const {
    const Json* info = object(key, false);
    if (!info) return;
    ObjectReader t(m_ctx, *info, at(key));
    std::vector<std::string_view> known = {"index", "texCoord"};
    known.insert(known.end(), extra_members.begin(), extra_members.end());
    for (auto it = info->begin(); it != info->end(); ++it) {
        const std::string& k = it.key();
        if (k != "extensions" && k != "extras" && std::find(known.begin(), known.end(), k) == known.end())
            m_ctx.report.warning(t.at(k), "unexpected property");
    }
    t.index("index", "textures", true);
    t.integer("texCoord", false, at_least(0));
    if (std::find(extra_members.begin(), extra_members.end(), "scale") != extra_members.end()) t.number("scale", false);
    if (std::find(extra_members.begin(), extra_members.end(), "strength") != extra_members.end())
        t.number("strength", false, unit_interval());
    t.extensions(Kind::texture_info);
    if (const Json* ext = t.find("extensions"); ext && ext->is_object()) {
        const auto tt = ext->find("KHR_texture_transform");
        if (tt != ext->end() && tt->is_object()) {
            ObjectReader x(m_ctx, *tt, child_path(t.at("extensions"), "KHR_texture_transform"));
            x.known_members({"offset", "rotation", "scale", "texCoord"});
            x.numbers("offset", false, {2});
            x.number("rotation", false);
            x.numbers("scale", false, {2});
            x.integer("texCoord", false, at_least(0));
        }
    }
}

} // namespace pm::detail::gltf
