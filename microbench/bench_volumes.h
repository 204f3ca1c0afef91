// The real volumes the micro-benchmarks run on, read once each: the MRI brain (mricron-data)
// and the 16-bit CT head (../shared/data beside the checkout). Null where the file is missing.
#pragma once
#include <filesystem>
#include <string>

#include "volume/read_volume.h"

namespace voltex::bench {

inline const Volume* mri_brain() {
    static const Volume v = [] {
        const char* path = "/usr/share/mricron/templates/ch2better.nii.gz";
        return std::filesystem::exists(path) ? read_volume(path, nullptr) : Volume{};
    }();
    return v.voxel_count() > 1 ? &v : nullptr;
}

inline const Volume* ct_head() {
    static const Volume v = [] {
        const std::string path = std::string(VOLTEX_SOURCE_DIR) + "/../shared/data/CThead_256x256x113_int16be.raw.gz";
        if (!std::filesystem::exists(path)) return Volume{};
        ReadOptions o;
        o.raw = RawOptions{{256, 256, 113}, VoxelType::I16, true, {1, 1, 2}, 0};
        return read_volume(path, o);
    }();
    return v.voxel_count() > 1 ? &v : nullptr;
}

}  // namespace voltex::bench
