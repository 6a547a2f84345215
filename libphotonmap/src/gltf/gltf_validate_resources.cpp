// Buffers (and where their bytes come from), buffer views, accessors and
// images: the objects that describe binary data.
#include "gltf_image_check.hpp"
#include "gltf_uri.hpp"
#include "gltf_validation_context.hpp"

#include <algorithm>

namespace pm::detail::gltf {

namespace {

// Image files are read up to this size; larger ones are not inspected.
constexpr std::size_t kMaxImageBytes = std::size_t(64) << 20;

void resolve_buffer_data(Context& ctx, BufferInfo& b, const ObjectReader& r, std::size_t index,
                         std::span<const unsigned char> glb_bin, bool has_glb_bin, const ResourceAccess& access) {
    const auto uri = r.string("uri", false);
    const std::size_t need = std::size_t(b.byte_length);
    auto short_data = [&](std::size_t actual, const std::string& path) {
        ctx.report.error(path, "actual data length " + std::to_string(actual) +
                                   " is less than the declared byteLength " + std::to_string(need));
    };

    if (!uri) {
        if (r.has("uri")) return; // wrong type, reported
        if (ctx.glb && index == 0) {
            if (!has_glb_bin) {
                ctx.report.error(r.path(), "buffer refers to the GLB BIN chunk, but the file has none");
            } else if (glb_bin.size() < need) {
                short_data(glb_bin.size(), r.path());
            } else {
                if (glb_bin.size() > need + 3)
                    ctx.report.warning(r.path(), "GLB BIN chunk has " + std::to_string(glb_bin.size() - need) +
                                                     " bytes of extra padding");
                b.has_data = true;
                b.data = glb_bin.subspan(0, need);
            }
        } else {
            b.unavailable_reason = "buffer " + std::to_string(index) + " has no uri (its data is not provided)";
        }
        return;
    }

    const std::string up = r.at("uri");
    if (is_data_uri(*uri)) {
        std::string error;
        auto decoded = parse_data_uri(*uri, error);
        if (!decoded) {
            ctx.report.error(up, "invalid data URI: " + error);
            return;
        }
        if (decoded->media_type != "application/octet-stream" && decoded->media_type != "application/gltf-buffer") {
            ctx.report.error(up, "data URI media type must be 'application/octet-stream' or "
                                 "'application/gltf-buffer', found '" + decoded->media_type + "'");
            return;
        }
        if (ctx.glb) ctx.report.warning(up, "data URI used in a GLB container");
        if (decoded->bytes.size() < need) {
            short_data(decoded->bytes.size(), r.path());
            return;
        }
        b.owned = std::move(decoded->bytes);
    } else {
        std::string error;
        const UriKind kind = classify_uri(*uri, error);
        if (kind == UriKind::invalid) {
            ctx.report.error(up, "invalid URI '" + *uri + "': " + error);
            return;
        }
        if (kind == UriKind::absolute) {
            if (!access.allow_external_files) {
                ctx.report.error(up, "external uri '" + *uri +
                                         "' refused: only self-contained input (GLB or data: URIs) is accepted");
                return;
            }
            ctx.report.warning(up, "non-relative URI '" + *uri + "' is never fetched; buffer data not available");
            b.unavailable_reason = "buffer " + std::to_string(index) + " has a remote uri that is never fetched";
            return;
        }
        auto bytes = read_relative_uri(access, *uri, need, error);
        if (!bytes) {
            ctx.report.error(up, error);
            return;
        }
        if (bytes->size() < need) {
            short_data(bytes->size(), r.path());
            return;
        }
        b.owned = std::move(*bytes);
    }
    b.has_data = true;
    b.data = std::span<const unsigned char>(b.owned).subspan(0, need);
}

// Offset + length inside `limit`, written without overflow.
bool fits(std::int64_t offset, std::int64_t length, std::int64_t limit) {
    return offset >= 0 && length >= 0 && offset <= limit && length <= limit - offset;
}

void check_sparse(Context& ctx, AccessorInfo& a, const ObjectReader& r) {
    const Json* sparse = r.object("sparse", false);
    if (!sparse) return;
    ObjectReader s(ctx, *sparse, r.at("sparse"));
    s.known_members({"count", "indices", "values"});
    s.extensions(Kind::other);
    SparseInfo info;
    const auto count = s.integer("count", true, size_range(1));
    bool ok = count.has_value();
    if (count) {
        info.count = *count;
        if (a.defined && *count > a.count) {
            ctx.report.error(s.at("count"), "sparse accessor overrides " + std::to_string(*count) +
                                                " elements, more than the accessor's count " + std::to_string(a.count));
            ok = false;
        }
    }
    const Json* indices = s.object("indices", true);
    const Json* values = s.object("values", true);
    if (indices) {
        ObjectReader ir(ctx, *indices, s.at("indices"));
        ir.known_members({"bufferView", "byteOffset", "componentType"});
        ir.extensions(Kind::other);
        const auto view = ir.index("bufferView", "bufferViews", true);
        const auto offset = ir.integer("byteOffset", false, size_range(0));
        const auto type = ir.int_enumeration("componentType", true, {kUnsignedByte, kUnsignedShort, kUnsignedInt}, true);
        ok = ok && view && type && (offset || !ir.has("byteOffset"));
        if (view) {
            info.indices_view = *view;
            ctx.use_view(*view, ViewUsage::other, ir.at("bufferView"));
            if (ctx.views[std::size_t(*view)].byte_stride != 0)
                ctx.report.error(ir.at("bufferView"), "bufferView " + std::to_string(*view) +
                                                          " of sparse indices must not define byteStride");
        }
        info.indices_offset = offset.value_or(0);
        info.indices_type = int(type.value_or(0));
    } else {
        ok = false;
    }
    if (values) {
        ObjectReader vr(ctx, *values, s.at("values"));
        vr.known_members({"bufferView", "byteOffset"});
        vr.extensions(Kind::other);
        const auto view = vr.index("bufferView", "bufferViews", true);
        const auto offset = vr.integer("byteOffset", false, size_range(0));
        ok = ok && view && (offset || !vr.has("byteOffset"));
        if (view) {
            info.values_view = *view;
            ctx.use_view(*view, ViewUsage::other, vr.at("bufferView"));
            if (ctx.views[std::size_t(*view)].byte_stride != 0)
                ctx.report.error(vr.at("bufferView"), "bufferView " + std::to_string(*view) +
                                                          " of sparse values must not define byteStride");
        }
        info.values_offset = offset.value_or(0);
    } else {
        ok = false;
    }

    // Both arrays must fit their views (tightly packed).
    if (ok && a.defined) {
        auto check_part = [&](std::int64_t view, std::int64_t offset, std::int64_t elem, int align,
                              const std::string& path) {
            const BufferViewInfo& v = ctx.views[std::size_t(view)];
            if (!v.defined) return false;
            if (align > 0 && (v.byte_offset + offset) % align != 0) {
                ctx.report.error(path, "total byteOffset " + std::to_string(v.byte_offset + offset) +
                                           " is not a multiple of the component size " + std::to_string(align));
                return false;
            }
            if (info.count > v.byte_length / elem + 1 || !fits(offset, info.count * elem, v.byte_length)) {
                ctx.report.error(path, "sparse data (offset " + std::to_string(offset) + ", " +
                                           std::to_string(info.count) + " x " + std::to_string(elem) +
                                           " bytes) does not fit bufferView " + std::to_string(view) + " of " +
                                           std::to_string(v.byte_length) + " bytes");
                return false;
            }
            return v.fits;
        };
        const int isize = component_size(info.indices_type);
        const bool ifits = check_part(info.indices_view, info.indices_offset, isize, isize, s.at("indices"));
        const bool vfits = check_part(info.values_view, info.values_offset, std::int64_t(a.element_size()),
                                      component_size(a.component_type), s.at("values"));
        info.fits = ifits && vfits;
    }
    a.sparse = info;
}

void check_accessor(Context& ctx, AccessorInfo& a, const Json& obj, const std::string& path) {
    ObjectReader r(ctx, obj, path);
    r.known_members({"bufferView", "byteOffset", "componentType", "normalized", "count", "type", "max", "min",
                     "sparse", "name"});
    r.extensions(Kind::accessor);
    r.string("name", false);
    const auto component_type =
        r.int_enumeration("componentType", true, {kByte, kUnsignedByte, kShort, kUnsignedShort, kUnsignedInt, kFloat},
                          true);
    const auto count = r.integer("count", true, size_range(1));
    const auto type = r.enumeration("type", true, {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"});
    const auto view = r.index("bufferView", "bufferViews", false);
    const auto offset = r.integer("byteOffset", false, size_range(0));
    if (r.has("byteOffset") && !r.has("bufferView"))
        ctx.report.error(r.at("byteOffset"), "byteOffset requires 'bufferView' to be defined");
    a.normalized = r.boolean("normalized").value_or(false);
    if (a.normalized && component_type && (*component_type == kFloat || *component_type == kUnsignedInt))
        ctx.report.error(r.at("normalized"), "only (unsigned) byte and short accessors can be normalized");

    a.component_type = int(component_type.value_or(0));
    a.type = type.value_or("");
    a.components = component_count(a.type);
    a.count = count.value_or(0);
    a.buffer_view = view.value_or(-1);
    a.byte_offset = offset.value_or(0);
    a.defined = component_type && count && a.components > 0 && (view || !r.has("bufferView")) &&
                (offset || !r.has("byteOffset"));

    if (a.components > 0) {
        if (const auto mn = r.numbers("min", false, {std::size_t(a.components)})) a.min = *mn, a.has_min = true;
        if (const auto mx = r.numbers("max", false, {std::size_t(a.components)})) a.max = *mx, a.has_max = true;
    } else {
        r.numbers("min", false, {});
        r.numbers("max", false, {});
    }

    check_sparse(ctx, a, r);

    // Layout of the base data inside its bufferView.
    a.fits = a.defined && a.buffer_view < 0;
    if (!a.defined || a.buffer_view < 0) return;
    const BufferViewInfo& v = ctx.views[std::size_t(a.buffer_view)];
    if (!v.defined) return;
    const std::int64_t csize = component_size(a.component_type);
    const std::int64_t elem = std::int64_t(a.element_size());
    bool ok = true;
    if (a.byte_offset % csize != 0) {
        ctx.report.error(r.at("byteOffset"), "byteOffset " + std::to_string(a.byte_offset) +
                                                 " is not a multiple of the component size " + std::to_string(csize));
        ok = false;
    }
    if (a.type.rfind("MAT", 0) == 0 && a.byte_offset % 4 != 0) {
        ctx.report.error(r.at("byteOffset"), "matrix accessors must be aligned to 4-byte boundaries");
        ok = false;
    }
    if ((v.byte_offset + a.byte_offset) % csize != 0) {
        ctx.report.error(path, "total byteOffset " + std::to_string(v.byte_offset + a.byte_offset) +
                                   " is not a multiple of the component size " + std::to_string(csize));
        ok = false;
    }
    const std::int64_t stride = v.byte_stride != 0 ? v.byte_stride : elem;
    if (v.byte_stride != 0 && v.byte_stride < elem) {
        ctx.report.error(path, "bufferView " + std::to_string(a.buffer_view) + " byteStride " +
                                   std::to_string(v.byte_stride) + " is less than the element size " +
                                   std::to_string(elem));
        return;
    }
    // offset + stride * (count - 1) + elem <= view length, without overflow.
    const std::int64_t last = std::int64_t(a.last_element_size());
    const bool too_many = a.count - 1 > v.byte_length / stride;
    if (too_many || !fits(a.byte_offset, stride * (a.count - 1) + last, v.byte_length)) {
        const std::string length = too_many ? "more than " + std::to_string(v.byte_length)
                                            : std::to_string(stride * (a.count - 1) + last);
        ctx.report.error(a.byte_offset >= v.byte_length ? r.at("byteOffset") : path,
                         "accessor (offset " + std::to_string(a.byte_offset) + ", length " + length +
                             ") does not fit bufferView " + std::to_string(a.buffer_view) + " of " +
                             std::to_string(v.byte_length) + " bytes");
        return;
    }
    a.fits = ok;
}

void check_image_object(Context& ctx, std::size_t index, const Json& obj, const std::string& path,
                 const ResourceAccess& access) {
    ObjectReader r(ctx, obj, path);
    r.known_members({"uri", "mimeType", "bufferView", "name"});
    r.extensions(Kind::image);
    r.string("name", false);
    const auto declared = r.enumeration("mimeType", false, {"image/jpeg", "image/png", "image/webp", "image/ktx2",
                                                            "image/avif"});
    if (r.has("uri") == r.has("bufferView")) {
        ctx.report.error(path, "exactly one of 'bufferView' and 'uri' must be defined");
        return;
    }
    std::string mime = declared.value_or("");
    std::vector<unsigned char> owned;
    std::span<const unsigned char> bytes;
    bool have_bytes = false;
    std::string bytes_path = path;
    std::string uri_media_type;

    if (r.has("bufferView")) {
        const auto view = r.index("bufferView", "bufferViews", false);
        if (!declared) ctx.report.error(r.at("bufferView"), "'mimeType' must be defined with 'bufferView'");
        if (!view) return;
        ctx.use_view(*view, ViewUsage::other, r.at("bufferView"));
        const BufferViewInfo& v = ctx.views[std::size_t(*view)];
        if (v.byte_stride != 0)
            ctx.report.error(r.at("bufferView"), "bufferView " + std::to_string(*view) +
                                                     " holds image data and must not define byteStride");
        if (v.defined && v.fits && ctx.buffers[std::size_t(v.buffer)].has_data) {
            bytes = ctx.buffers[std::size_t(v.buffer)].data.subspan(std::size_t(v.byte_offset),
                                                                     std::size_t(v.byte_length));
            have_bytes = true;
        }
    } else if (const auto uri = r.string("uri", false)) {
        const std::string up = r.at("uri");
        bytes_path = up;
        std::string error;
        if (is_data_uri(*uri)) {
            auto decoded = parse_data_uri(*uri, error);
            if (!decoded) {
                ctx.report.error(up, "invalid data URI: " + error);
                return;
            }
            if (ctx.glb) ctx.report.warning(up, "data URI used in a GLB container");
            uri_media_type = decoded->media_type;
            owned = std::move(decoded->bytes);
        } else {
            const UriKind kind = classify_uri(*uri, error);
            if (kind == UriKind::invalid) {
                ctx.report.error(up, "invalid URI '" + *uri + "': " + error);
                return;
            }
            if (kind == UriKind::absolute) {
                if (!access.allow_external_files)
                    ctx.report.error(up, "external uri '" + *uri +
                                             "' refused: only self-contained input (GLB or data: URIs) is accepted");
                else
                    ctx.report.warning(up, "non-relative URI '" + *uri + "' is never fetched");
                return;
            }
            std::uintmax_t size = 0;
            auto file = read_relative_uri(access, *uri, kMaxImageBytes, error, &size);
            if (!file) {
                ctx.report.error(up, error);
                return;
            }
            if (size <= kMaxImageBytes) owned = std::move(*file); // larger ones exist but are not inspected
        }
        bytes = owned;
        have_bytes = !bytes.empty() || is_data_uri(*uri);
    }

    if (have_bytes) {
        const ImageCheck check = check_image(bytes);
        if (check.mime_type.empty()) {
            ctx.report.warning(path, "image format not recognized");
        } else {
            if (!uri_media_type.empty() && uri_media_type != check.mime_type) {
                ctx.report.error(bytes_path, "data URI media type '" + uri_media_type +
                                                 "' does not match the embedded " + check.mime_type + " data");
                return;
            }
            if (declared && *declared != check.mime_type)
                ctx.report.error(bytes_path, "image data is " + check.mime_type + " but mimeType is " + *declared);
            if (check.truncated) ctx.report.error(path, "unexpected end of " + check.mime_type + " image data");
            else if (!check.problem.empty()) ctx.report.error(path, "invalid image data: " + check.problem);
            if (mime.empty()) mime = check.mime_type;
        }
    }
    if (mime.empty()) mime = uri_media_type;
    ctx.image_mime[index] = mime;
    // Kept for the loader, which decodes the images the materials use.
    if (have_bytes) ctx.image_bytes[index] = owned.empty() ? std::vector<unsigned char>(bytes.begin(), bytes.end())
                                                           : std::move(owned);
    static const std::pair<const char*, const char*> needs_extension[] = {
        {"image/webp", "EXT_texture_webp"}, {"image/ktx2", "KHR_texture_basisu"}, {"image/avif", "EXT_texture_avif"}};
    for (const auto& [type, extension] : needs_extension)
        if (mime == type && !ctx.uses(extension))
            ctx.report.error(path, std::string("'") + type + "' images require the " + extension + " extension");
}

} // namespace

void check_buffers(Context& ctx, std::span<const unsigned char> glb_bin, bool has_glb_bin,
                   const ResourceAccess& access) {
    ctx.buffers.resize(ctx.size("buffers"));
    for (std::size_t i = 0; i < ctx.buffers.size(); ++i) {
        const Json* obj = ctx.item("buffers", i);
        if (!obj) continue;
        const std::string path = child_path("buffers", i);
        ObjectReader r(ctx, *obj, path);
        r.known_members({"uri", "byteLength", "name"});
        r.extensions(Kind::buffer);
        r.string("name", false);
        BufferInfo& b = ctx.buffers[i];
        const auto length = r.integer("byteLength", true, size_range(1));
        if (!length) continue;
        b.byte_length = *length;
        b.defined = true;
        resolve_buffer_data(ctx, b, r, i, glb_bin, has_glb_bin, access);
    }
}

void check_buffer_views(Context& ctx) {
    ctx.views.resize(ctx.size("bufferViews"));
    for (std::size_t i = 0; i < ctx.views.size(); ++i) {
        const Json* obj = ctx.item("bufferViews", i);
        if (!obj) continue;
        const std::string path = child_path("bufferViews", i);
        ObjectReader r(ctx, *obj, path);
        r.known_members({"buffer", "byteOffset", "byteLength", "byteStride", "target", "name"});
        r.extensions(Kind::buffer_view);
        r.string("name", false);
        BufferViewInfo& v = ctx.views[i];
        const auto buffer = r.index("buffer", "buffers", true);
        const auto offset = r.integer("byteOffset", false, size_range(0));
        const auto length = r.integer("byteLength", true, size_range(1));
        const auto stride = r.integer("byteStride", false, {4, 252, false, false});
        const auto target = r.int_enumeration("target", false, {kArrayBuffer, kElementArrayBuffer}, false);
        if (stride && *stride % 4 != 0) ctx.report.error(r.at("byteStride"), "byteStride " + std::to_string(*stride) +
                                                                                  " is not a multiple of 4");
        v.buffer = buffer.value_or(-1);
        v.byte_offset = offset.value_or(0);
        v.byte_length = length.value_or(0);
        v.byte_stride = stride.value_or(0);
        v.target = int(target.value_or(0));
        if (v.target == kArrayBuffer) v.usage = ViewUsage::vertex;
        if (v.target == kElementArrayBuffer) v.usage = ViewUsage::index;
        if (stride && v.target == kElementArrayBuffer)
            ctx.report.error(r.at("byteStride"), "only buffer views with vertex data can have byteStride");
        if (stride && length && *stride > *length)
            ctx.report.error(r.at("byteStride"), "byteStride " + std::to_string(*stride) +
                                                     " is greater than byteLength " + std::to_string(*length));
        v.defined = buffer && length && (offset || !r.has("byteOffset")) && (stride || !r.has("byteStride"));
        if (!v.defined) continue;
        const BufferInfo& b = ctx.buffers[std::size_t(v.buffer)];
        if (!b.defined) continue;
        if (!fits(v.byte_offset, v.byte_length, b.byte_length)) {
            ctx.report.error(v.byte_offset >= b.byte_length ? r.at("byteOffset") : r.at("byteLength"),
                             "bufferView (offset " + std::to_string(v.byte_offset) + ", length " +
                                 std::to_string(v.byte_length) + ") does not fit buffer " + std::to_string(v.buffer) +
                                 " of " + std::to_string(b.byte_length) + " bytes");
            continue;
        }
        v.fits = true;
    }
}

void check_accessors(Context& ctx) {
    ctx.accessors.resize(ctx.size("accessors"));
    for (std::size_t i = 0; i < ctx.accessors.size(); ++i)
        if (const Json* obj = ctx.item("accessors", i))
            check_accessor(ctx, ctx.accessors[i], *obj, child_path("accessors", i));
}

void check_images(Context& ctx, const ResourceAccess& access) {
    ctx.image_mime.assign(ctx.size("images"), std::string());
    ctx.image_bytes.assign(ctx.size("images"), {});
    for (std::size_t i = 0; i < ctx.image_mime.size(); ++i)
        if (const Json* obj = ctx.item("images", i)) check_image_object(ctx, i, *obj, child_path("images", i), access);
}

} // namespace pm::detail::gltf
