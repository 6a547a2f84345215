#pragma once
// Rewrites a validated document into what the parser (tinygltf) can read
// and the scene builder needs.
#include "gltf_validation.hpp"
#include "gltf_validation_context.hpp"

namespace pm::detail::gltf {

// `ctx` holds what validation learned about `doc`; ctx.root is not used.
PreparedGltf make_parser_input(Context& ctx, Json doc);

} // namespace pm::detail::gltf
