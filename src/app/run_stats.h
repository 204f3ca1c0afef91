// --stats FILE.json: what a run did, how long each stage took, how much device memory it
// used, and the settings that decide its accuracy, so a figure in a report can be traced.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "gpu/vulkan_context.h"
#include "scene/gpu_scene.h"
#include "scene/prepared_scene.h"

namespace voltex {

nlohmann::json scene_settings_json(const PreparedScene& scene);
nlohmann::json ledger_json(const MemoryLedger& ledger);
void write_json_file(const std::string& path, const nlohmann::json& j);

}  // namespace voltex
