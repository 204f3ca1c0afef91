// KTX 2.0 texture files (the texture cache reads these back).
#include <map>

#include "codec/ktx2.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = voltex::fuzz::scratch_file("input.ktx2", data, size);
    std::map<std::string, std::string> key_values;
    voltex::fuzz::only_voltex_errors([&] { voltex::read_ktx2(path, &key_values); });
    return 0;
}
