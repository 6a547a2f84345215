#include "gltf_validation.hpp"

#include "gltf_builder_input.hpp"
#include "gltf_uri.hpp"
#include "gltf_validation_context.hpp"
#include <photonmap/error.hpp>

#include <algorithm>
#include <cctype>

namespace pm::detail {

namespace {

using gltf::Json;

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

std::optional<Json> parse_json(std::span<const unsigned char> text, gltf::Report& report) {
    if (text.size() >= 3 && text[0] == 0xEF && text[1] == 0xBB && text[2] == 0xBF) {
        report.error("", "invalid JSON: byte order mark (BOM) at the start of the UTF-8 stream");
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

ParsedGltf parse_gltf(std::span<const unsigned char> bytes, const std::string& source, const JsonLimits& limits) {
    ParsedGltf out;
    out.source = source;
    if (bytes.empty()) throw SceneError(source + ": empty input");
    if (bytes.size() > (std::size_t(1) << 31)) throw SceneError(source + ": input larger than 2 GiB");
    std::span<const unsigned char> text = bytes;
    // GLB by its magic, or by its name unless the bytes are plainly JSON.
    const auto first = std::find_if(bytes.begin(), bytes.end(), [](unsigned char c) { return !std::isspace(c); });
    out.glb = gltf::looks_like_glb(bytes) || (ends_with_glb(source) && (first == bytes.end() || *first != '{'));
    if (out.glb) {
        out.chunks = gltf::read_glb(bytes, out.report);
        text = out.chunks.json;
    }
    std::optional<Json> doc;
    if (!out.glb || out.chunks.has_json) {
        if (text.empty()) out.report.error("", "invalid JSON: the document is empty");
        else {
            // Scanned first: a deep or huge text costs far more parsed than it weighs.
            if (const JsonScan scan = scan_json(text, limits); scan.crossed != JsonScan::Crossed::nothing)
                throw JsonLimitError(source + ": invalid JSON: " + scan.message(limits), ErrorLocation{source, ""},
                                     scan.crossed);
            doc = parse_json(text, out.report);
        }
    }
    throw_if_errors(out.report, source);
    out.document = std::move(*doc);
    return out;
}

PreparedGltf prepare_gltf(ParsedGltf parsed, const GltfValidationOptions& options) {
    gltf::Context ctx;
    const std::string& source = options.source;
    ctx.report = std::move(parsed.report);
    ctx.glb = parsed.glb;
    const gltf::GlbChunks& chunks = parsed.chunks;
    Json* doc = &parsed.document;
    ctx.root = doc;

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
                                     e.get<std::string>() + " is not supported",
                                 ErrorLocation{source, gltf::child_path("extensionsRequired", i)});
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

    PreparedGltf out = gltf::make_builder_input(ctx, std::move(*doc));
    std::vector<std::string> warnings;
    for (const gltf::Issue& w : ctx.report.warnings()) warnings.push_back(format_issue(w));
    if (ctx.report.dropped_warnings() > 0)
        warnings.push_back(std::to_string(ctx.report.dropped_warnings()) + " more validation warnings");
    warnings.insert(warnings.end(), out.warnings.begin(), out.warnings.end());
    out.warnings = std::move(warnings);
    return out;
}

} // namespace pm::detail
