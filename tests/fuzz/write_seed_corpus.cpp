// Writes the loader fuzzer's seed scenes into a directory: small scenes made
// with the tests' GltfBuilder (boxes, spheres, glass, mirrors, every light
// type, cameras), each as glTF JSON with a data: URI and as GLB.
#include "../support/gltf_builder.hpp"

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace {

std::vector<unsigned char> base64_decode(const std::string& in) {
    std::vector<unsigned char> out;
    unsigned value = 0;
    int bits = -8;
    for (unsigned char c : in) {
        int d;
        if (c >= 'A' && c <= 'Z') d = c - 'A';
        else if (c >= 'a' && c <= 'z') d = c - 'a' + 26;
        else if (c >= '0' && c <= '9') d = c - '0' + 52;
        else if (c == '+') d = 62;
        else if (c == '/') d = 63;
        else break; // '=' padding ends the data
        value = (value << 6) | unsigned(d);
        bits += 6;
        if (bits >= 0) {
            out.push_back((value >> bits) & 0xff);
            bits -= 8;
        }
    }
    return out;
}

void put_u32(std::vector<unsigned char>& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back((v >> (8 * i)) & 0xff);
}

// The same scene as GLB: the data: URI becomes the binary chunk.
std::vector<unsigned char> to_glb(const std::string& json_text) {
    nlohmann::json doc = nlohmann::json::parse(json_text);
    std::vector<unsigned char> bin;
    if (doc.contains("buffers")) {
        const std::string uri = doc["buffers"][0]["uri"];
        bin = base64_decode(uri.substr(uri.find(',') + 1));
        doc["buffers"][0].erase("uri");
    }
    std::string json = doc.dump();
    while (json.size() % 4) json += ' ';
    while (bin.size() % 4) bin.push_back(0);
    std::vector<unsigned char> out;
    const std::uint32_t total = 12 + 8 + std::uint32_t(json.size()) + (bin.empty() ? 0 : 8 + std::uint32_t(bin.size()));
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    put_u32(out, 2);
    put_u32(out, total);
    put_u32(out, std::uint32_t(json.size()));
    out.insert(out.end(), {'J', 'S', 'O', 'N'});
    out.insert(out.end(), json.begin(), json.end());
    if (!bin.empty()) {
        put_u32(out, std::uint32_t(bin.size()));
        out.insert(out.end(), {'B', 'I', 'N', '\0'});
        out.insert(out.end(), bin.begin(), bin.end());
    }
    return out;
}

void write(const std::string& path, const void* data, std::size_t size) {
    std::ofstream f(path, std::ios::binary);
    f.write(static_cast<const char*>(data), std::streamsize(size));
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s <output directory>\n", argv[0]);
        return 2;
    }
    const std::string dir = argv[1];
    std::vector<std::pair<std::string, pm::test::GltfBuilder>> scenes;
    {
        pm::test::GltfBuilder b; // a closed diffuse room with an area light
        b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(0.6f)), true);
        b.quad({-0.3f, 0.99f, -0.3f}, {0.3f, 0.99f, -0.3f}, {0.3f, 0.99f, 0.3f}, {-0.3f, 0.99f, 0.3f},
               b.emissive(glm::vec3(5.0f)));
        b.camera({0, 0, 0.9f}, {0, 0, 0, 1}, 1.0f);
        scenes.emplace_back("room", std::move(b));
    }
    {
        pm::test::GltfBuilder b; // glass and mirror spheres, point and spot lights
        b.quad({-2, -1, -2}, {-2, -1, 2}, {2, -1, 2}, {2, -1, -2}, b.diffuse({0.5f, 0.4f, 0.3f}));
        b.sphere({-0.5f, -0.5f, 0}, 0.5f, b.glass(1.5f), 12);
        b.sphere({0.6f, -0.6f, 0}, 0.4f, b.mirror(glm::vec3(0.9f), 0.2f), 12);
        b.point_light({0, 1, 0}, glm::vec3(1.0f), 10.0f);
        b.spot_light({1, 1, 1}, pm::test::look_rotation(glm::normalize(glm::vec3(-1, -1, -1))), 20.0f, 0.2f, 0.5f);
        scenes.emplace_back("spheres", std::move(b));
    }
    {
        pm::test::GltfBuilder b; // a directional light over a thin-walled glass pane
        b.quad({-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}, b.diffuse(glm::vec3(0.8f)));
        b.quad({-1, 0.5f, -1}, {-1, 0.5f, 1}, {1, 0.5f, 1}, {1, 0.5f, -1}, b.glass(1.33f, false));
        b.directional_light(pm::test::look_rotation(glm::normalize(glm::vec3(0.2f, -1, 0.1f))), 3.0f);
        b.camera({0, 3, 3}, pm::test::look_rotation(glm::normalize(glm::vec3(0, -1, -1))), 0.8f);
        scenes.emplace_back("pane", std::move(b));
    }
    {
        pm::test::GltfBuilder b; // an emissive sphere in a mirror box
        b.box({-1, -1, -1}, {1, 1, 1}, b.mirror(), true);
        b.sphere({0, 0, 0}, 0.2f, b.emissive(glm::vec3(2.0f), glm::vec3(0.5f)), 8);
        b.camera({0, 0, 0.8f}, {0, 0, 0, 1}, 1.2f);
        scenes.emplace_back("mirror-box", std::move(b));
    }
    for (const auto& [name, b] : scenes) {
        const std::string json = b.json();
        write(dir + "/" + name + ".gltf", json.data(), json.size());
        const std::vector<unsigned char> glb = to_glb(json);
        write(dir + "/" + name + ".glb", glb.data(), glb.size());
        b.load(); // every seed loads
    }
    return 0;
}
