#include "util/colour_error.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace voltex {

ColourError colour_error(const std::vector<float>& a, const std::vector<float>& b, glm::vec3 background) {
    if (a.size() != b.size() || a.size() % 3 != 0)
        throw std::invalid_argument("colour_error: images of " + std::to_string(a.size()) + " and " +
                                    std::to_string(b.size()) + " values");
    ColourError e;
    double sum[3] = {0, 0, 0}, gr = 0, gb = 0;
    uint64_t n = 0;
    for (std::size_t i = 0; i < a.size(); i += 3) {
        bool fg = false;
        for (int c = 0; c < 3; ++c) fg = fg || std::abs(double(b[i + c]) - double(background[c])) > 2.0 / 255;
        if (!fg) continue;
        ++n;
        for (int c = 0; c < 3; ++c) sum[c] += 255.0 * (double(a[i + c]) - double(b[i + c]));
        gr += 255.0 * std::abs((double(a[i + 1]) - a[i]) - (double(b[i + 1]) - b[i]));
        gb += 255.0 * std::abs((double(a[i + 1]) - a[i + 2]) - (double(b[i + 1]) - b[i + 2]));
    }
    e.foreground_pixels = n;
    if (n == 0) return e;
    for (int c = 0; c < 3; ++c) e.bias[c] = sum[c] / double(n);
    e.chroma_gr = gr / double(n), e.chroma_gb = gb / double(n);
    return e;
}

}  // namespace voltex
