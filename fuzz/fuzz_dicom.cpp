// One DICOM file, parsed and decoded from memory: the structure walk, GDCM's parser and
// decoders, and voltex's field checks.
#include <span>

#include "fuzz_support.h"
#include "volume/dicom_slice.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    voltex::fuzz::only_voltex_errors([&] { voltex::read_dicom_slice(std::span(data, size), "input.dcm", true); });
    return 0;
}
