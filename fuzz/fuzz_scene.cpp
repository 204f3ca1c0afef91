// Scene JSON. Only parsing: the volumes a scene names are not read (base folder /nonexistent).
#include "fuzz_support.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    voltex::fuzz::only_voltex_errors([&] { voltex::parse_scene(text, "input.json", "/nonexistent"); });
    return 0;
}
