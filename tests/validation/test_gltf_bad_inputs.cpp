// Hand-made bad glTF inputs: each is refused with a SceneError whose message
// names the element that is wrong. A valid one-triangle document is the
// starting point (and is checked to load), so that each case breaks one thing.
#include <photonmap/error.hpp>
#include <photonmap/gltf_input.hpp>
#include <photonmap/json_scan.hpp>
#include <photonmap/scene.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace {

using nlohmann::json;

std::string base64(const std::vector<unsigned char>& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < in.size(); i += 3) {
        const unsigned v = unsigned(in[i]) << 16 | (i + 1 < in.size() ? unsigned(in[i + 1]) << 8 : 0u) |
                           (i + 2 < in.size() ? unsigned(in[i + 2]) : 0u);
        out += t[v >> 18];
        out += t[(v >> 12) & 63];
        out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? t[v & 63] : '=';
    }
    return out;
}

// Float xyz positions, then uint16 indices padded to 4 bytes.
std::vector<unsigned char> triangle_bytes(const std::vector<float>& pos, const std::vector<std::uint16_t>& idx) {
    std::vector<unsigned char> bin(pos.size() * 4 + (idx.size() * 2 + 3) / 4 * 4, 0);
    std::memcpy(bin.data(), pos.data(), pos.size() * 4);
    std::memcpy(bin.data() + pos.size() * 4, idx.data(), idx.size() * 2);
    return bin;
}

// A valid one-triangle glTF with its buffer as a data: URI; `edit` breaks it.
json triangle(const std::function<void(json&)>& edit = {}, std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0},
              std::vector<std::uint16_t> idx = {0, 1, 2}) {
    const std::vector<unsigned char> bin = triangle_bytes(pos, idx);
    std::vector<float> lo(3, INFINITY), hi(3, -INFINITY);
    for (std::size_t i = 0; i < pos.size(); ++i)
        if (std::isfinite(pos[i])) lo[i % 3] = std::min(lo[i % 3], pos[i]), hi[i % 3] = std::max(hi[i % 3], pos[i]);
    json doc = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
        {"accessors",
         {{{"bufferView", 0}, {"componentType", 5126}, {"count", pos.size() / 3}, {"type", "VEC3"}, {"min", lo},
           {"max", hi}},
          {{"bufferView", 1}, {"componentType", 5123}, {"count", idx.size()}, {"type", "SCALAR"}}}},
        {"bufferViews",
         {{{"buffer", 0}, {"byteLength", pos.size() * 4}, {"target", 34962}},
          {{"buffer", 0}, {"byteOffset", pos.size() * 4}, {"byteLength", idx.size() * 2}, {"target", 34963}}}},
        {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}}},
    };
    if (edit) edit(doc);
    return doc;
}

std::shared_ptr<const pm::Scene> load_text(const std::string& text, bool allow_files = false,
                                           const std::filesystem::path& base_dir = {}) {
    return pm::Scene::load_from_memory({reinterpret_cast<const unsigned char*>(text.data()), text.size()},
                                       {.allow_external_files = allow_files, .source_name = "bad.gltf"}, base_dir);
}

// Asserts a SceneError whose message contains every one of `parts`.
void expect_refused(const std::function<void()>& load, std::initializer_list<std::string> parts) {
    try {
        load();
        ADD_FAILURE() << "loaded, expected a SceneError mentioning " << *parts.begin();
    } catch (const pm::SceneError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind("bad.gltf: ", 0), 0u) << what;
        for (const std::string& p : parts) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not a SceneError: " << e.what();
    }
}

void expect_refused(const json& doc, std::initializer_list<std::string> parts) {
    expect_refused([&] { load_text(doc.dump()); }, parts);
}

std::vector<unsigned char> to_glb(json doc) {
    const std::string uri = doc["buffers"][0]["uri"];
    doc["buffers"][0].erase("uri");
    // Decode the test's own data URI back to bytes.
    const std::string b64 = uri.substr(uri.find(',') + 1);
    std::vector<unsigned char> bin;
    std::uint32_t acc = 0;
    int bits = 0;
    for (char c : b64) {
        const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        if (c == '=') break;
        acc = acc << 6 | std::uint32_t(std::strchr(t, c) - t);
        if ((bits += 6) >= 8) bin.push_back((unsigned char)(acc >> (bits -= 8)));
    }
    std::string text = doc.dump();
    while (text.size() % 4) text += ' ';
    while (bin.size() % 4) bin.push_back(0);
    std::vector<unsigned char> out;
    auto u32 = [&](std::uint32_t v) {
        for (int i = 0; i < 4; ++i) out.push_back((unsigned char)(v >> (8 * i)));
    };
    u32(0x46546C67), u32(2), u32(std::uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    u32(std::uint32_t(text.size())), u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    u32(std::uint32_t(bin.size())), u32(0x004E4942);
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
}

TEST(GltfBadInputs, TheStartingPointLoads) {
    const auto scene = load_text(triangle().dump());
    EXPECT_EQ(scene->triangle_count(), 1u);
    const std::vector<unsigned char> glb = to_glb(triangle());
    EXPECT_EQ(pm::Scene::load_from_memory(glb, {.allow_external_files = false, .source_name = "ok.glb"})->triangle_count(),
              1u);
}

TEST(GltfBadInputs, MalformedJson) {
    expect_refused([] { load_text(R"({"asset": {"version": "2.0"}, "nodes": [)"); }, {"invalid JSON"});
    expect_refused([] { load_text("\xEF\xBB\xBF{\"asset\": {\"version\": \"2.0\"}}"); }, {"invalid JSON", "BOM"});
    expect_refused([] { load_text(R"([{"asset": {"version": "2.0"}}])"); }, {"must be an object"});
    expect_refused([] { load_text(std::string(100000, '[') + std::string(100000, ']')); }, {"nested deeper"});
    expect_refused([] { load_text(R"({"asset": {"version": "1.0"}})"); }, {"asset.version"});
}

TEST(GltfBadInputs, JsonPastTheLoadOptionsLimitsIsRefusedBeforeParsing) {
    const std::string text = triangle().dump();
    const std::span<const unsigned char> bytes(reinterpret_cast<const unsigned char*>(text.data()), text.size());
    auto crossed = [&](pm::JsonLimits limits) {
        try {
            pm::Scene::load_from_memory(bytes, {.source_name = "bad.gltf", .json = limits});
        } catch (const pm::JsonLimitError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("bad.gltf: invalid JSON: ", 0), 0u) << e.what();
            EXPECT_EQ(e.where().file, "bad.gltf");
            return e.crossed();
        }
        return pm::JsonScan::Crossed::nothing;
    };
    // The triangle nests 5 deep (meshes[0].primitives[0].attributes) and holds ~100 values.
    EXPECT_EQ(crossed({.max_depth = 4}), pm::JsonScan::Crossed::depth);
    EXPECT_EQ(crossed({.max_depth = 64, .max_values = 20}), pm::JsonScan::Crossed::values);
    EXPECT_EQ(crossed({.max_depth = 64, .max_values = 1000}), pm::JsonScan::Crossed::nothing);
}

TEST(GltfBadInputs, AnInputReadOnceLoadsOnce) {
    // Instanced on three nodes (one of them a child): three triangles once loaded.
    const json doc = triangle([](json& d) {
        d["nodes"] = {{{"mesh", 0}, {"children", {1}}}, {{"mesh", 0}, {"translation", {0, 0, 1}}},
                      {{"mesh", 0}, {"translation", {0, 0, 2}}}};
        d["scenes"][0]["nodes"] = {0, 2};
    });
    const std::string text = doc.dump();
    const std::span<const unsigned char> bytes(reinterpret_cast<const unsigned char*>(text.data()), text.size());
    const pm::LoadOptions options{.source_name = "ok.gltf"};
    pm::GltfInput input = pm::GltfInput::read(bytes, options);
    EXPECT_FALSE(input.is_glb());
    EXPECT_EQ(input.instanced_triangles(), 3u);
    EXPECT_EQ(pm::Scene::load(std::move(input), options)->triangle_count(), 3u);
    // Its document went into that scene.
    EXPECT_THROW(pm::Scene::load(std::move(input), options), pm::SceneError);

    const std::vector<unsigned char> glb = to_glb(triangle());
    pm::GltfInput binary = pm::GltfInput::read(glb, options);
    EXPECT_TRUE(binary.is_glb());
    EXPECT_EQ(binary.instanced_triangles(), 1u);
    EXPECT_EQ(pm::Scene::load(std::move(binary), options)->triangle_count(), 1u);

    // Refusals of the read itself name the source.
    expect_refused([] { pm::GltfInput::read({}, {.source_name = "bad.gltf"}); }, {"empty input"});
    expect_refused([] {
        const std::string broken = R"({"asset": )";
        pm::GltfInput::read({reinterpret_cast<const unsigned char*>(broken.data()), broken.size()},
                            {.source_name = "bad.gltf"});
    }, {"invalid JSON"});
}

TEST(GltfBadInputs, IndexOutOfRange) {
    expect_refused(triangle({}, {0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 7}),
                   {"meshes[0].primitives[0].indices", "value 7", "3 vertices"});
    expect_refused(triangle([](json& d) { d["meshes"][0]["primitives"][0]["indices"] = 9; }),
                   {"meshes[0].primitives[0].indices", "unresolved reference", "accessors[9]"});
}

TEST(GltfBadInputs, AccessorExceedsItsBufferView) {
    expect_refused(triangle([](json& d) { d["accessors"][0]["count"] = 4; }),
                   {"accessors[0]", "does not fit bufferView 0"});
    // A huge count is refused from the numbers alone, without allocating it.
    expect_refused(triangle([](json& d) { d["accessors"][0]["count"] = 1000000000000LL; }),
                   {"accessors[0]", "does not fit bufferView 0"});
    expect_refused(triangle([](json& d) { d["bufferViews"][1]["byteLength"] = 4000; }),
                   {"bufferViews[1].byteLength", "does not fit buffer 0"});
}

TEST(GltfBadInputs, MissingBuffer) {
    expect_refused(triangle([](json& d) { d["bufferViews"][0]["buffer"] = 3; }),
                   {"bufferViews[0].buffer", "unresolved reference", "buffers[3]"});
    const json doc = triangle([](json& d) { d["buffers"][0]["uri"] = "missing.bin"; });
    const auto dir = std::filesystem::temp_directory_path();
    expect_refused([&] { load_text(doc.dump(), true, dir); }, {"buffers[0].uri", "not found", "missing.bin"});
    expect_refused(triangle([](json& d) { d["buffers"][0]["uri"] = "data:application/octet-stream;base64,AAAA"; }),
                   {"buffers[0]", "less than the declared byteLength"});
    expect_refused(triangle([](json& d) { d["buffers"][0]["uri"] = "data:application/octet-stream;base64,A`AA"; }),
                   {"buffers[0].uri", "base64"});
}

TEST(GltfBadInputs, NanPosition) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    expect_refused(triangle({}, {0, 0, 0, nan, 0, 0, 0, 1, 0}), {"accessors[0]", "element 3 is NaN"});
}

TEST(GltfBadInputs, AllTrianglesDegenerate) {
    expect_refused(triangle({}, {0, 0, 0, 1, 1, 1, 2, 2, 2}), {"mesh 0 primitive 0", "degenerate"});
}

// Errors of the builder (past validation) carry their element as the
// validator's do: a JSON path, and what a reference names.
TEST(GltfBadInputs, BuilderErrorsNameTheirElement) {
    auto element = [](const json& doc) {
        try {
            load_text(doc.dump());
        } catch (const pm::SceneError& e) {
            EXPECT_EQ(e.where().file, "bad.gltf");
            return e.where().element;
        }
        return std::string("loaded");
    };
    EXPECT_EQ(element(triangle({}, {0, 0, 0, 1, 1, 1, 2, 2, 2})), "meshes[0].primitives[0]");
    // Valid numbers whose product with the node's scale is past 1e18.
    EXPECT_EQ(element(triangle([](json& d) { d["nodes"][0]["scale"] = {1e30, 1e30, 1e30}; })),
              "nodes[0] → meshes[0].primitives[0].attributes.POSITION → accessors[0]");
}

TEST(GltfBadInputs, UnsupportedRequiredExtension) {
    expect_refused(triangle([](json& d) {
                       d["extensionsUsed"] = {"KHR_draco_mesh_compression"};
                       d["extensionsRequired"] = {"KHR_draco_mesh_compression"};
                   }),
                   {"extensionsRequired[0]", "KHR_draco_mesh_compression", "not supported"});
    // Required, but not declared as used.
    expect_refused(triangle([](json& d) { d["extensionsRequired"] = {"KHR_materials_unlit"}; }),
                   {"extensionsRequired", "extensionsUsed"});
}

TEST(GltfBadInputs, NodeCycle) {
    expect_refused(triangle([](json& d) {
                       d["nodes"] = {{{"mesh", 0}, {"children", {1}}}, {{"children", {2}}}, {{"children", {1}}}};
                   }),
                   {"nodes[1]", "loop"});
    expect_refused(triangle([](json& d) { d["nodes"] = {{{"mesh", 0}, {"children", {0}}}}; }), {"nodes[0]", "loop"});
}

TEST(GltfBadInputs, BadCameraYfov) {
    for (double yfov : {-1.0, 0.0}) {
        expect_refused(triangle([&](json& d) {
                           d["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", yfov}, {"znear", 0.1}}}}};
                           d["nodes"].push_back({{"camera", 0}});
                           d["scenes"][0]["nodes"].push_back(1);
                       }),
                       {"cameras[0].perspective.yfov", "out of range"});
    }
    expect_refused(triangle([](json& d) {
                       d["cameras"] = {{{"type", "perspective"},
                                        {"perspective", {{"yfov", 0.8}, {"znear", 1.0}, {"zfar", 0.5}}}}};
                   }),
                   {"cameras[0].perspective", "zfar"});
}

TEST(GltfBadInputs, SpotConeInnerNotBelowOuter) {
    for (double inner : {0.5, 0.7}) {
        expect_refused(triangle([&](json& d) {
                           d["extensionsUsed"] = {"KHR_lights_punctual"};
                           d["extensions"]["KHR_lights_punctual"]["lights"] = {
                               {{"type", "spot"}, {"intensity", 10}, {"spot", {{"innerConeAngle", inner}, {"outerConeAngle", 0.5}}}}};
                           d["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
                           d["scenes"][0]["nodes"].push_back(1);
                       }),
                       {"extensions.KHR_lights_punctual.lights[0].spot.outerConeAngle", "innerConeAngle"});
    }
}

TEST(GltfBadInputs, ExternalFileRefusedWhenNotAllowed) {
    for (const char* uri : {"triangle.bin", "/etc/hostname", "../../etc/hostname", "file:///etc/hostname",
                            "http://127.0.0.1:9/buffer.bin"})
        expect_refused(triangle([&](json& d) { d["buffers"][0]["uri"] = uri; }), {"buffers[0].uri", "refused"});
    expect_refused(triangle([](json& d) { d["images"] = {{{"uri", "texture.png"}}}; }), {"images[0].uri", "refused"});
}

TEST(GltfBadInputs, TruncatedGlb) {
    const std::vector<unsigned char> glb = to_glb(triangle());
    for (std::size_t cut : {std::size_t(0), std::size_t(10), std::size_t(30), glb.size() / 2, glb.size() - 7}) {
        const std::vector<unsigned char> part(glb.begin(), glb.begin() + std::ptrdiff_t(cut));
        expect_refused([&] { pm::Scene::load_from_memory(part, {.allow_external_files = false, .source_name = "bad.gltf"}); },
                       {cut == 0 ? "empty input" : "GLB byte"});
    }
    std::vector<unsigned char> bad_version = glb;
    bad_version[4] = 1;
    expect_refused([&] { pm::Scene::load_from_memory(bad_version, {.allow_external_files = false, .source_name = "bad.gltf"}); },
                   {"GLB byte 4", "version 1"});
}

TEST(GltfBadInputs, MinMaxMustMatchTheData) {
    expect_refused(triangle([](json& d) { d["accessors"][0]["max"] = {1, 1, 5}; }),
                   {"accessors[0].max[2]", "does not match the actual maximum"});
    expect_refused(triangle([](json& d) { d["accessors"][0].erase("min"); }),
                   {"meshes[0].primitives[0].attributes.POSITION", "min"});
}

TEST(GltfBadInputs, TypeErrorsNameTheMember) {
    expect_refused(triangle([](json& d) { d["accessors"][0]["componentType"] = "FLOAT"; }),
                   {"accessors[0].componentType", "must be an integer"});
    expect_refused(triangle([](json& d) { d["meshes"][0]["primitives"][0]["mode"] = 9; }),
                   {"meshes[0].primitives[0].mode", "invalid value 9"});
    expect_refused(triangle([](json& d) { d["nodes"][0]["rotation"] = {0, 0, 0, 2}; }), {"nodes[0].rotation"});
    expect_refused(triangle([](json& d) { d["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
                                          d["nodes"][0]["translation"] = {1, 2, 3}; }),
                   {"nodes[0].matrix", "not both"});
}

// Many instances of one mesh would be copied into a huge scene: refused from the counts.
TEST(GltfBadInputs, InstancingBeyondTheLimit) {
    std::vector<std::uint16_t> idx;
    for (int t = 0; t < 1000; ++t) idx.insert(idx.end(), {0, 1, 2});
    const json doc = triangle(
        [](json& d) {
            for (int n = 0; n < 40000; ++n) {
                d["nodes"].push_back({{"mesh", 0}});
                d["scenes"][0]["nodes"].push_back(n + 1);
            }
        },
        {0, 0, 0, 1, 0, 0, 0, 1, 0}, idx);
    expect_refused(doc, {"scenes[0]", "instances", "triangles"});
}

// A file with very many errors costs bounded memory and gives a bounded message.
TEST(GltfBadInputs, ManyErrorsGiveOneShortMessage) {
    json doc = {{"asset", {{"version", "2.0"}}}, {"accessors", json::array()}};
    for (int i = 0; i < 50000; ++i) doc["accessors"].push_back(json::object());
    try {
        load_text(doc.dump());
        ADD_FAILURE() << "loaded";
    } catch (const pm::SceneError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("accessors[0].componentType"), std::string::npos) << what;
        EXPECT_NE(what.find("149999 more errors"), std::string::npos) << what;
        EXPECT_LT(what.size(), 2000u);
    }
}

} // namespace
