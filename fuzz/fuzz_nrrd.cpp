// NRRD headers and their attached data (detached "data file" names resolve in the scratch
// folder, where nothing else lies).
#include "fuzz_support.h"
#include "volume/nrrd_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = voltex::fuzz::scratch_file("input.nrrd", data, size);
    voltex::fuzz::only_voltex_errors([&] { voltex::read_nrrd(path); });
    return 0;
}
