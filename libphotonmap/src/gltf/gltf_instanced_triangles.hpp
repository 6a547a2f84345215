#pragma once
// Triangles of a glTF document once every node's mesh is instanced, from the
// accessors' counts alone (no buffer decoded). The document is not validated
// yet: anything malformed counts as nothing.
#include <nlohmann/json_fwd.hpp>

#include <cstdint>

namespace pm::detail {

std::uint64_t instanced_triangles(const nlohmann::json& doc);

} // namespace pm::detail
