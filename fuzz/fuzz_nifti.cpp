// NIfTI-1 files, plain or gzip-compressed (the reader sniffs the gzip magic).
#include "fuzz_support.h"
#include "volume/nifti_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = voltex::fuzz::scratch_file("input.nii", data, size);
    voltex::fuzz::only_voltex_errors([&] { voltex::read_nifti(path); });
    return 0;
}
