#include "gltf_validation.hpp"

#include "glb_container.hpp"
#include "gltf_parser_input.hpp"
#include "gltf_uri.hpp"
#include "gltf_validation_context.hpp"
#include <photonmap/error.hpp>

#include <algorithm>
#include <cctype>

namespace pm::detail {

namespace {

using gltf::Json;

constexpr std::size_t kMaxJsonDepth = 256;
constexpr std::size_t kMaxErrorsInMessage = 4;

std::string format_issue(const gltf::Issue& issue) {
    return issue.path.empty() ? issue.message : issue.path + ": " + issue.message;
}

// Throws the collected errors as one SceneError: the first in full, then a few more.
void throw_if_errors(const gltf::Report& report, const std::string& source) {
    const auto& errors = report.errors();
    if (errors.empty()) return;
    const std::size_t total = report.error_count();
    std::string message = source + ": " + format_issue(errors.front());
    if (total > 1) {
        message += " (and " + std::to_string(total - 1) + " more error" + (total > 2 ? "s" : "") + ": ";
        for (std::size_t i = 1; i < std::min(errors.size(), kMaxErrorsInMessage); ++i)
            message += (i > 1 ? "; " : "") + format_issue(errors[i]);
        if (total > kMaxErrorsInMessage) message += "; ...";
        message += ")";
    }
    throw SceneError(message, ErrorLocation{source, errors.front().path});
}

bool ends_with_glb(const std::string& name) {
    if (name.size() < 4) return false;
    std::string ext = name.substr(name.size() - 4);
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext == ".glb";
}

// Nesting depth of arrays and objects, without parsing (a deep document
// would otherwise exhaust the stack of a recursive parser).
std::size_t json_depth(std::span<const unsigned char> text) {
    std::size_t depth = 0, deepest = 0;
    bool in_string = false, escaped = false;
    for (const unsigned char c : text) {
        if (in_string) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') in_string = false;
            continue;
        }
        if (c == '"') in_string = true;
        else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
        else if ((c == ']' || c == '}') && depth > 0) --depth;
    }
    return deepest;
}

std::optional<Json> parse_json(std::span<const unsigned char> text, gltf::Report& report) {
    if (text.size() >= 3 && text[0] == 0xEF && text[1] == 0xBB && text[2] == 0xBF) {
        report.error("", "invalid JSON: byte order mark (BOM) at the start of the UTF-8 stream");
        return std::nullopt;
    }
    if (json_depth(text) > kMaxJsonDepth) {
        report.error("", "invalid JSON: nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
        return std::nullopt;
    }
    try {
        Json doc = Json::parse(text.begin(), text.end());
        if (!doc.is_object()) {
            report.error("", "the JSON document must be an object, found " + gltf::describe(doc));
            return std::nullopt;
        }
        return doc;
    } catch (const Json::exception& e) {
        std::string what = e.what();
        // "[json.exception.parse_error.101] parse error at line 1, column 2: ..." -> from "parse error".
        if (const std::size_t at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
        report.error("", "invalid JSON: " + what);
        return std::nullopt;
    }
}

} // namespace

PreparedGltf prepare_gltf(std::span<const unsigned char> bytes, const GltfValidationOptions& options) {
    gltf::Context ctx;
    const std::string& source = options.source;

    // Container and JSON.
    std::span<const unsigned char> text = bytes;
    gltf::GlbChunks chunks;
    // GLB by its magic, or by its name unless the bytes are plainly JSON.
    const auto first = std::find_if(bytes.begin(), bytes.end(), [](unsigned char c) { return !std::isspace(c); });
    ctx.glb = gltf::looks_like_glb(bytes) || (ends_with_glb(source) && (first == bytes.end() || *first != '{'));
    if (ctx.glb) {
        chunks = gltf::read_glb(bytes, ctx.report);
        text = chunks.json;
    }
    std::optional<Json> doc;
    if (!ctx.glb || chunks.has_json) {
        if (text.empty()) ctx.report.error("", "invalid JSON: the document is empty");
        else doc = parse_json(text, ctx.report);
    }
    throw_if_errors(ctx.report, source);
    ctx.root = &*doc;

    // Declarations first: a required extension the loader cannot honour
    // makes everything else moot.
    gltf::check_root(ctx);
    if (const auto req = doc->find("extensionsRequired"); req != doc->end() && req->is_array())
        for (std::size_t i = 0; i < req->size(); ++i) {
            const Json& e = (*req)[i];
            if (!e.is_string()) continue;
            const auto& supported = options.supported_required_extensions;
            if (std::find(supported.begin(), supported.end(), e.get<std::string>()) == supported.end())
                throw SceneError(source + ": " + gltf::child_path("extensionsRequired", i) + ": required extension " +
                                 e.get<std::string>() + " is not supported");
        }

    // Objects, their references, then the data.
    const gltf::ResourceAccess access{options.base_dir, options.allow_external_files};
    gltf::check_buffers(ctx, chunks.bin, chunks.has_bin, access);
    gltf::check_buffer_views(ctx);
    gltf::check_accessors(ctx);
    gltf::check_images(ctx, access);
    gltf::check_materials_and_textures(ctx);
    gltf::check_cameras(ctx);
    gltf::check_root_extensions(ctx);
    gltf::check_meshes(ctx);
    gltf::check_nodes_and_scenes(ctx);
    gltf::check_skins(ctx);
    gltf::check_animations(ctx);
    if (!ctx.report.has_errors()) gltf::check_accessor_data(ctx);
    throw_if_errors(ctx.report, source);

    PreparedGltf out = gltf::make_parser_input(ctx, std::move(*doc));
    std::vector<std::string> warnings;
    for (const gltf::Issue& w : ctx.report.warnings()) warnings.push_back(format_issue(w));
    if (ctx.report.dropped_warnings() > 0)
        warnings.push_back(std::to_string(ctx.report.dropped_warnings()) + " more validation warnings");
    warnings.insert(warnings.end(), out.warnings.begin(), out.warnings.end());
    out.warnings = std::move(warnings);
    return out;
}

} // namespace pm::detail
