// Regression-suite JSON (`voltex regress`). Only parsing: nothing is rendered or read.
#include "app/regress_suite.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    voltex::fuzz::only_voltex_errors([&] { voltex::parse_suite(text, "/nonexistent/suite.json"); });
    return 0;
}
