#include "gltf_builder_input.hpp"

namespace pm::detail::gltf {

namespace {

// Sparse accessors without a bufferView are expanded by the builder; past
// this count such geometry is skipped instead.
constexpr std::int64_t kMaxZeroBasedVertices = std::int64_t(1) << 20;

// Why the values of an accessor cannot be read, or empty when they can.
std::string missing_data(const Context& ctx, std::int64_t index) {
    const AccessorInfo& a = ctx.accessors[std::size_t(index)];
    auto view_data = [&](std::int64_t view) -> std::string {
        const BufferViewInfo& v = ctx.views[std::size_t(view)];
        const BufferInfo& b = ctx.buffers[std::size_t(v.buffer)];
        return b.has_data ? std::string() : b.unavailable_reason;
    };
    if (a.buffer_view >= 0) {
        if (std::string why = view_data(a.buffer_view); !why.empty()) return why;
    } else if (!a.sparse) {
        return "it has no bufferView (all zeros)";
    } else if (a.count > kMaxZeroBasedVertices) {
        return "it has no bufferView and " + std::to_string(a.count) + " elements";
    }
    if (a.sparse) {
        if (std::string why = view_data(a.sparse->indices_view); !why.empty()) return why;
        if (std::string why = view_data(a.sparse->values_view); !why.empty()) return why;
    }
    return {};
}

Json* member(Json& obj, const char* key) {
    if (!obj.is_object()) return nullptr;
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}

} // namespace

PreparedGltf make_builder_input(Context& ctx, Json doc) {
    PreparedGltf out;

    // Buffers travel as bytes beside the document; one without data becomes
    // a single zero byte (nothing the builder reads refers to it, see below).
    if (Json* buffers = member(doc, "buffers")) {
        for (std::size_t i = 0; i < buffers->size(); ++i) {
            BufferInfo& b = ctx.buffers[i];
            std::vector<unsigned char> bytes;
            if (b.has_data) {
                if (!b.owned.empty()) {
                    b.owned.resize(b.data.size());
                    bytes = std::move(b.owned);
                } else {
                    bytes.assign(b.data.begin(), b.data.end());
                }
            } else {
                bytes.assign(1, 0);
            }
            Json& obj = (*buffers)[i];
            obj["byteLength"] = bytes.size();
            obj.erase("uri"); // a data: URI is most of a .gltf's text; its bytes are decoded

            out.buffers.push_back(std::move(bytes));
        }
    }
    // Images travel as bytes beside the document (decoded by the loader);
    // animations are not used.
    out.images = std::move(ctx.image_bytes);
    out.image_mime = std::move(ctx.image_mime);
    out.image_mime.resize(out.images.size());
    doc.erase("images");
    doc.erase("animations");
    if (Json* accessors = member(doc, "accessors"))
        for (std::size_t i = 0; i < accessors->size(); ++i)
            if (ctx.accessors[i].components == 0) (*accessors)[i]["type"] = "SCALAR"; // unknown type, unused

    // Geometry without data is not rendered.
    Json* meshes = member(doc, "meshes");
    for (const PrimitiveInfo& p : ctx.primitives) {
        if (!meshes) break;
        Json& prim = (*meshes)[p.mesh]["primitives"][p.index];
        std::string why;
        if (p.position >= 0) {
            if (std::string m = missing_data(ctx, p.position); !m.empty())
                why = "POSITION accessor " + std::to_string(p.position) + " has no data: " + m;
        }
        if (why.empty() && p.indices >= 0) {
            const AccessorInfo& a = ctx.accessors[std::size_t(p.indices)];
            if (a.buffer_view < 0) why = "indices accessor " + std::to_string(p.indices) + " has no bufferView";
            else if (std::string m = missing_data(ctx, p.indices); !m.empty())
                why = "indices accessor " + std::to_string(p.indices) + " has no data: " + m;
        }
        if (!why.empty()) {
            out.warnings.push_back(p.path + ": not rendered: " + why);
            prim["attributes"] = Json::object();
            prim.erase("indices");
            continue;
        }
        if (p.normal >= 0)
            if (std::string m = missing_data(ctx, p.normal); !m.empty()) {
                out.warnings.push_back(p.path + ": NORMAL ignored: accessor " + std::to_string(p.normal) +
                                       " has no data: " + m);
                prim["attributes"].erase("NORMAL");
            }
    }

    // Node references the builder cannot use: unknown light types and
    // perspective cameras with yfov >= pi (both only warnings in glTF).
    const Json* lights = nullptr;
    if (Json* ext = member(doc, "extensions"))
        if (Json* l = member(*ext, "KHR_lights_punctual")) lights = member(*l, "lights");
    const Json* cameras = member(doc, "cameras");
    if (Json* nodes = member(doc, "nodes")) {
        for (std::size_t n = 0; n < nodes->size(); ++n) {
            Json& node = (*nodes)[n];
            const std::string np = child_path("nodes", n);
            if (Json* ext = member(node, "extensions"))
                if (Json* l = member(*ext, "KHR_lights_punctual"); l && lights && l->contains("light")) {
                    const Json& light = (*lights)[std::size_t((*l)["light"].get<std::int64_t>())];
                    const std::string type = light.value("type", "");
                    if (type != "point" && type != "spot" && type != "directional") {
                        out.warnings.push_back(np + ": light of unknown type '" + type + "' ignored");
                        ext->erase("KHR_lights_punctual");
                    }
                }
            if (const Json* cam = member(node, "camera"); cam && cameras) {
                const Json& camera = (*cameras)[std::size_t(cam->get<std::int64_t>())];
                const auto persp = camera.find("perspective");
                if (camera.value("type", "") == "perspective" && persp != camera.end() &&
                    persp->value("yfov", 1.0) >= 3.14159) {
                    out.warnings.push_back(np + ": camera " + std::to_string(cam->get<std::int64_t>()) +
                                           " ignored: yfov is not less than pi");
                    node.erase("camera");
                }
            }
        }
    }
    out.document = std::move(doc);
    return out;
}

} // namespace pm::detail::gltf
