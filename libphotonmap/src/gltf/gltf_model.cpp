#include "gltf_model.hpp"

#include "gltf_json_member.hpp"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <climits>
#include <cmath>
#include <string_view>

namespace pm::detail {

namespace {

using Json = nlohmann::json;

const Json* member(const Json& obj, const char* key) { return json_member(obj, key); }

// Out-of-range numbers become `fallback`: the validator refused them already.
int integer(const Json& obj, const char* key, int fallback) {
    const Json* v = member(obj, key);
    if (!v || !v->is_number()) return fallback;
    const double d = v->get<double>();
    return std::isfinite(d) && d >= double(INT_MIN) && d <= double(INT_MAX) ? int(d) : fallback;
}

std::size_t size(const Json& obj, const char* key) {
    const Json* v = member(obj, key);
    if (!v || !v->is_number()) return 0;
    if (v->is_number_unsigned()) return std::size_t(v->get<std::uint64_t>());
    const double d = v->get<double>();
    return std::isfinite(d) && d > 0.0 && d < 9007199254740992.0 ? std::size_t(d) : 0;
}

double number(const Json& obj, const char* key, double fallback) {
    const Json* v = member(obj, key);
    return v && v->is_number() ? v->get<double>() : fallback;
}

bool boolean(const Json& obj, const char* key, bool fallback) {
    const Json* v = member(obj, key);
    return v && v->is_boolean() ? v->get<bool>() : fallback;
}

std::string string(const Json& obj, const char* key, std::string fallback = {}) {
    const Json* v = member(obj, key);
    return v && v->is_string() ? v->get<std::string>() : fallback;
}

std::vector<double> numbers(const Json& obj, const char* key) {
    std::vector<double> out;
    if (const Json* v = member(obj, key); v && v->is_array())
        for (const Json& e : *v)
            if (e.is_number()) out.push_back(e.get<double>());
    return out;
}

std::vector<int> integers(const Json& obj, const char* key) {
    std::vector<int> out;
    if (const Json* v = member(obj, key); v && v->is_array())
        for (const Json& e : *v)
            if (e.is_number()) {
                const double d = e.get<double>();
                out.push_back(std::isfinite(d) && d >= 0.0 && d <= double(INT_MAX) ? int(d) : -1);
            }
    return out;
}

// As tinygltf's own conversion: integral numbers in int range are ints (the
// environment reads "bufferView" with IsInt), nulls are left out.
tinygltf::Value value(const Json& v) {
    switch (v.type()) {
    case Json::value_t::object: {
        tinygltf::Value::Object o;
        for (const auto& [k, e] : v.items())
            if (!e.is_null()) o.emplace(k, value(e));
        return tinygltf::Value(std::move(o));
    }
    case Json::value_t::array: {
        tinygltf::Value::Array a;
        a.reserve(v.size());
        for (const Json& e : v)
            if (!e.is_null()) a.push_back(value(e));
        return tinygltf::Value(std::move(a));
    }
    case Json::value_t::string: return tinygltf::Value(v.get<std::string>());
    case Json::value_t::boolean: return tinygltf::Value(v.get<bool>());
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: {
        const double d = v.get<double>();
        if (std::floor(d) == d && d >= double(INT_MIN) && d <= double(INT_MAX)) return tinygltf::Value(int(d));
        return tinygltf::Value(d);
    }
    default: return {};
    }
}

// Extensions whose value is an object, as tinygltf keeps them.
tinygltf::ExtensionMap extensions(const Json& obj) {
    tinygltf::ExtensionMap out;
    if (const Json* e = member(obj, "extensions"); e && e->is_object())
        for (const auto& [k, v] : e->items())
            if (v.is_object()) out.emplace(k, value(v));
    return out;
}

tinygltf::Value extras(const Json& obj) {
    const Json* e = member(obj, "extras");
    return e ? value(*e) : tinygltf::Value();
}

// The elements of a top-level array that are objects; others map to defaults.
template <class T, class Fill>
std::vector<T> collection(const Json& parent, const char* key, Fill fill) {
    std::vector<T> out;
    if (const Json* arr = member(parent, key); arr && arr->is_array()) {
        out.resize(arr->size());
        for (std::size_t i = 0; i < arr->size(); ++i)
            if ((*arr)[i].is_object()) fill((*arr)[i], out[i]);
    }
    return out;
}

int type_of(const std::string& t) {
    if (t == "SCALAR") return TINYGLTF_TYPE_SCALAR;
    if (t == "VEC2") return TINYGLTF_TYPE_VEC2;
    if (t == "VEC3") return TINYGLTF_TYPE_VEC3;
    if (t == "VEC4") return TINYGLTF_TYPE_VEC4;
    if (t == "MAT2") return TINYGLTF_TYPE_MAT2;
    if (t == "MAT3") return TINYGLTF_TYPE_MAT3;
    if (t == "MAT4") return TINYGLTF_TYPE_MAT4;
    return -1;
}

void fill_accessor(const Json& j, tinygltf::Accessor& a) {
    a.name = string(j, "name");
    a.bufferView = integer(j, "bufferView", -1);
    a.byteOffset = size(j, "byteOffset");
    a.normalized = boolean(j, "normalized", false);
    a.componentType = integer(j, "componentType", -1);
    a.count = size(j, "count");
    a.type = type_of(string(j, "type"));
    a.minValues = numbers(j, "min");
    a.maxValues = numbers(j, "max");
    a.sparse.isSparse = false;
    if (const Json* s = member(j, "sparse"); s && s->is_object()) {
        a.sparse.isSparse = true;
        a.sparse.count = integer(*s, "count", 0);
        const Json* ind = member(*s, "indices");
        const Json* val = member(*s, "values");
        const Json none = Json::object();
        a.sparse.indices.bufferView = integer(ind ? *ind : none, "bufferView", -1);
        a.sparse.indices.byteOffset = integer(ind ? *ind : none, "byteOffset", 0);
        a.sparse.indices.componentType = integer(ind ? *ind : none, "componentType", -1);
        a.sparse.values.bufferView = integer(val ? *val : none, "bufferView", -1);
        a.sparse.values.byteOffset = integer(val ? *val : none, "byteOffset", 0);
    }
    a.extensions = extensions(j);
    a.extras = extras(j);
}

template <class Info>
void fill_texture_info(const Json& material, const char* key, Info& t) {
    const Json* j = member(material, key);
    if (!j || !j->is_object()) return;
    t.index = integer(*j, "index", -1);
    t.texCoord = integer(*j, "texCoord", 0);
    t.extensions = extensions(*j);
    t.extras = extras(*j);
}

void fill_material(const Json& j, tinygltf::Material& m) {
    m.name = string(j, "name");
    m.emissiveFactor = {0.0, 0.0, 0.0};
    if (std::vector<double> e = numbers(j, "emissiveFactor"); e.size() == 3) m.emissiveFactor = e;
    m.alphaMode = string(j, "alphaMode", "OPAQUE");
    m.alphaCutoff = number(j, "alphaCutoff", 0.5);
    m.doubleSided = boolean(j, "doubleSided", false);
    if (const Json* p = member(j, "pbrMetallicRoughness"); p && p->is_object()) {
        auto& pbr = m.pbrMetallicRoughness;
        if (std::vector<double> c = numbers(*p, "baseColorFactor"); c.size() == 4) pbr.baseColorFactor = c;
        pbr.metallicFactor = number(*p, "metallicFactor", 1.0);
        pbr.roughnessFactor = number(*p, "roughnessFactor", 1.0);
        fill_texture_info(*p, "baseColorTexture", pbr.baseColorTexture);
        fill_texture_info(*p, "metallicRoughnessTexture", pbr.metallicRoughnessTexture);
        pbr.extensions = extensions(*p);
        pbr.extras = extras(*p);
    }
    fill_texture_info(j, "normalTexture", m.normalTexture);
    if (const Json* n = member(j, "normalTexture")) m.normalTexture.scale = number(*n, "scale", 1.0);
    fill_texture_info(j, "occlusionTexture", m.occlusionTexture);
    if (const Json* o = member(j, "occlusionTexture")) m.occlusionTexture.strength = number(*o, "strength", 1.0);
    fill_texture_info(j, "emissiveTexture", m.emissiveTexture);
    m.extensions = extensions(j);
    m.extras = extras(j);
}

void fill_primitive(const Json& j, tinygltf::Primitive& p) {
    if (const Json* attrs = member(j, "attributes"); attrs && attrs->is_object())
        for (const auto& [name, index] : attrs->items())
            if (index.is_number()) p.attributes.emplace(name, integer(*attrs, name.c_str(), -1));
    p.indices = integer(j, "indices", -1);
    p.material = integer(j, "material", -1);
    p.mode = integer(j, "mode", -1);
    p.extensions = extensions(j);
    p.extras = extras(j);
}

void fill_node(const Json& j, tinygltf::Node& n) {
    n.name = string(j, "name");
    n.camera = integer(j, "camera", -1);
    n.mesh = integer(j, "mesh", -1);
    n.skin = integer(j, "skin", -1);
    n.children = integers(j, "children");
    n.matrix = numbers(j, "matrix");
    n.translation = numbers(j, "translation");
    n.rotation = numbers(j, "rotation");
    n.scale = numbers(j, "scale");
    n.weights = numbers(j, "weights");
    n.extensions = extensions(j);
    n.extras = extras(j);
}

void fill_camera(const Json& j, tinygltf::Camera& c) {
    c.name = string(j, "name");
    c.type = string(j, "type");
    if (const Json* p = member(j, "perspective"); p && p->is_object()) {
        c.perspective.yfov = number(*p, "yfov", 0.0);
        c.perspective.znear = number(*p, "znear", 0.0);
        c.perspective.zfar = number(*p, "zfar", 0.0);
        c.perspective.aspectRatio = number(*p, "aspectRatio", 0.0);
    }
    if (const Json* o = member(j, "orthographic"); o && o->is_object()) {
        c.orthographic.xmag = number(*o, "xmag", 0.0);
        c.orthographic.ymag = number(*o, "ymag", 0.0);
        c.orthographic.znear = number(*o, "znear", 0.0);
        c.orthographic.zfar = number(*o, "zfar", 0.0);
    }
    c.extensions = extensions(j);
    c.extras = extras(j);
}

void fill_light(const Json& j, tinygltf::Light& l) {
    l.name = string(j, "name");
    l.type = string(j, "type");
    l.color = numbers(j, "color");
    l.intensity = number(j, "intensity", 1.0);
    l.range = number(j, "range", 0.0);
    if (const Json* s = member(j, "spot"); s && s->is_object()) {
        l.spot.innerConeAngle = number(*s, "innerConeAngle", 0.0);
        l.spot.outerConeAngle = number(*s, "outerConeAngle", 0.7853981634);
    }
    l.extensions = extensions(j);
    l.extras = extras(j);
}

std::vector<std::string> strings(const Json& obj, const char* key) {
    std::vector<std::string> out;
    if (const Json* v = member(obj, key); v && v->is_array())
        for (const Json& e : *v)
            if (e.is_string()) out.push_back(e.get<std::string>());
    return out;
}

} // namespace

void fill_model(const Json& doc, std::vector<std::vector<unsigned char>>&& buffers, tinygltf::Model& model) {
    model.extensionsUsed = strings(doc, "extensionsUsed");
    model.extensionsRequired = strings(doc, "extensionsRequired");
    model.defaultScene = integer(doc, "scene", -1);
    model.scenes = collection<tinygltf::Scene>(doc, "scenes", [](const Json& j, tinygltf::Scene& s) {
        s.name = string(j, "name");
        s.nodes = integers(j, "nodes");
        s.extensions = extensions(j);
        s.extras = extras(j);
    });
    model.nodes = collection<tinygltf::Node>(doc, "nodes", fill_node);
    model.meshes = collection<tinygltf::Mesh>(doc, "meshes", [](const Json& j, tinygltf::Mesh& m) {
        m.name = string(j, "name");
        m.primitives = collection<tinygltf::Primitive>(j, "primitives", fill_primitive);
        m.weights = numbers(j, "weights");
        m.extensions = extensions(j);
        m.extras = extras(j);
    });
    model.accessors = collection<tinygltf::Accessor>(doc, "accessors", fill_accessor);
    model.bufferViews = collection<tinygltf::BufferView>(doc, "bufferViews", [](const Json& j, tinygltf::BufferView& v) {
        v.name = string(j, "name");
        v.buffer = integer(j, "buffer", -1);
        v.byteOffset = size(j, "byteOffset");
        v.byteLength = size(j, "byteLength");
        v.byteStride = size(j, "byteStride");
        v.target = integer(j, "target", 0);
        v.extensions = extensions(j);
        v.extras = extras(j);
    });
    model.buffers = collection<tinygltf::Buffer>(doc, "buffers", [](const Json& j, tinygltf::Buffer& b) {
        b.name = string(j, "name");
        b.extensions = extensions(j);
        b.extras = extras(j);
    });
    for (std::size_t i = 0; i < model.buffers.size() && i < buffers.size(); ++i)
        model.buffers[i].data = std::move(buffers[i]);
    model.materials = collection<tinygltf::Material>(doc, "materials", fill_material);
    model.textures = collection<tinygltf::Texture>(doc, "textures", [](const Json& j, tinygltf::Texture& t) {
        t.name = string(j, "name");
        t.sampler = integer(j, "sampler", -1);
        t.source = integer(j, "source", -1);
        t.extensions = extensions(j);
        t.extras = extras(j);
    });
    model.samplers = collection<tinygltf::Sampler>(doc, "samplers", [](const Json& j, tinygltf::Sampler& s) {
        s.name = string(j, "name");
        s.minFilter = integer(j, "minFilter", -1);
        s.magFilter = integer(j, "magFilter", -1);
        s.wrapS = integer(j, "wrapS", TINYGLTF_TEXTURE_WRAP_REPEAT);
        s.wrapT = integer(j, "wrapT", TINYGLTF_TEXTURE_WRAP_REPEAT);
        s.extensions = extensions(j);
        s.extras = extras(j);
    });
    model.cameras = collection<tinygltf::Camera>(doc, "cameras", fill_camera);
    if (const Json* ext = member(doc, "extensions"))
        if (const Json* punctual = member(*ext, "KHR_lights_punctual"))
            model.lights = collection<tinygltf::Light>(*punctual, "lights", fill_light);
    // Images and animations are not read from the model (the validator hands
    // the encoded images over; animations are not rendered).
    model.asset.version = "2.0";
    if (const Json* asset = member(doc, "asset")) {
        model.asset.version = string(*asset, "version", "2.0");
        model.asset.generator = string(*asset, "generator");
    }
    model.extensions = extensions(doc);
    model.extras = extras(doc);
}

} // namespace pm::detail
