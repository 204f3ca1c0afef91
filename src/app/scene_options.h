// The options shared by render, view, memory, bench and tradeoff (docs/architecture.md, section 3): a
// scene file, --volume additions, and settings that override the scene.
#pragma once
#include <string>

#include "app/cli_args.h"
#include "gpu/vulkan_context.h"
#include "scene/scene.h"

namespace voltex {

// Scene from the first positional argument (if any), --volume options, or the built-in
// default scene when neither is given; then the overriding options.
Scene scene_from_args(Args& args);

// The --raw-* options, if any were given.
std::optional<RawOptions> raw_options_from_args(Args& args);

// The Vulkan context the scene asks for (render.device, from --device or the scene file) with
// validation as --validation says (a flag `args` must know).
ContextOptions context_options(Args& args, const Scene& scene);

// Text for --help listing the shared options.
std::string shared_options_help();

}  // namespace voltex
