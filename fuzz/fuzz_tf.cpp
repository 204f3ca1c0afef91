// Transfer-function JSON, and evaluating what was accepted over the whole float range.
#include <cmath>
#include <limits>

#include "classify/transfer_function.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    voltex::fuzz::only_voltex_errors([&] {
        const voltex::TransferFunction tf = voltex::parse_transfer_function(text, "input.json");
        for (float x : {-std::numeric_limits<float>::max(), -1.0f, 0.0f, 0.5f, 1.0f, 1e30f}) {
            const voltex::Rgba c = voltex::evaluate(tf, x);
            if (!std::isfinite(c.r) || !std::isfinite(c.a)) std::abort();  // a TF yields finite colours
        }
    });
    return 0;
}
