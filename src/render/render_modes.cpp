#include "render/render_modes.h"

namespace voltex {

const char* blend_name(BlendMode b) {
    switch (b) {
    case BlendMode::Composite: return "composite";
    case BlendMode::Mip: return "mip";
    case BlendMode::MinIp: return "minip";
    case BlendMode::Average: return "average";
    }
    return "?";
}

std::optional<BlendMode> parse_blend(const std::string& s) {
    for (BlendMode b : {BlendMode::Composite, BlendMode::Mip, BlendMode::MinIp, BlendMode::Average})
        if (s == blend_name(b)) return b;
    return std::nullopt;
}

}  // namespace voltex
