// Colour error of a picture against a reference where it matters to a viewer: the mean
// signed difference per channel (bias: a picture darker or tinted on average) and the chroma
// error (a grey turned into a hue), over the foreground only, the pixels where the
// reference is not the background. PSNR hides both: a bias of 2/255 over a small
// foreground costs little PSNR and is plainly visible.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace voltex {

struct ColourError {
    double bias[3] = {0, 0, 0};  // mean of a - b per channel, 0..255 scale
    // Mean |(G - R)_a - (G - R)_b| and |(G - B)_a - (G - B)_b|, 0..255 scale: for a grey
    // reference, how far the picture's green strays from its red and blue.
    double chroma_gr = 0, chroma_gb = 0;
    uint64_t foreground_pixels = 0;
};

// `a_rgb`, `b_rgb`: width * height * 3 values in [0, 1] (b the reference). A pixel is
// foreground where b differs from `background` by more than 2/255 in some channel.
ColourError colour_error(const std::vector<float>& a_rgb, const std::vector<float>& b_rgb, glm::vec3 background);

}  // namespace voltex
