#pragma once
// The validated glTF document as the tinygltf::Model the scene builder
// reads, filled from the one nlohmann document the validator parsed.
// tinygltf 2.7 (Debian 12) parses only JSON text of its own (its parse
// functions are internal to its implementation), so giving it the text again
// would parse each load twice; the builder keeps tinygltf's data types.
#include <nlohmann/json_fwd.hpp>

#include <vector>

namespace tinygltf { class Model; }

namespace pm::detail {

// The members the builder, textures and environment read, with tinygltf's
// defaults for absent ones. `buffers[i]` becomes model.buffers[i].data.
// The document has been validated; the mapping still never trusts a type.
void fill_model(const nlohmann::json& doc, std::vector<std::vector<unsigned char>>&& buffers,
                tinygltf::Model& model);

} // namespace pm::detail
