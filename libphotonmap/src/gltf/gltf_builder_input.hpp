#pragma once
// Rewrites a validated document into what the scene builder needs: buffer
// bytes beside it, images as encoded bytes, geometry without data emptied.
#include "gltf_validation.hpp"
#include "gltf_validation_context.hpp"

namespace pm::detail::gltf {

// `ctx` holds what validation learned about `doc`; ctx.root is not used.
PreparedGltf make_builder_input(Context& ctx, Json doc);

} // namespace pm::detail::gltf
