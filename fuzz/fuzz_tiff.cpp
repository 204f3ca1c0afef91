// One TIFF file (any number of pages) from memory, through libtiff and voltex's tag checks.
#include <span>

#include "fuzz_support.h"
#include "volume/tiff_stack_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    voltex::fuzz::only_voltex_errors([&] { voltex::read_tiff_pages(std::span(data, size), "input.tif"); });
    return 0;
}
