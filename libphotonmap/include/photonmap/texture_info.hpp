#pragma once
// What a scene's decoded textures are and who uses them (`photonmap info`).
#include <string>
#include <vector>

namespace pm {

struct TextureInfo {
    int gltf_texture = -1; // index into the glTF's textures[]
    int gltf_image = -1;   // its source, images[]
    int width = 0, height = 0;
    std::string format;    // "PNG" or "JPEG" (what was decoded)
    int bits = 8;          // per channel, as stored: 8 or 16
    int channels = 4;      // as stored: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA
    bool srgb = false;     // decoded as sRGB colour (else linear data)
    // The material slots reading it: "material 0 'Duck' baseColorTexture (TEXCOORD_0)".
    std::vector<std::string> used_by;
};

} // namespace pm
