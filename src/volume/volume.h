// Volume: a scalar 3D grid as read from a file, before any transfer function.
//
// Values are held as float whatever the file's type: every u8/i16/u16 value is exact in float,
// and one representation keeps classification and the readers simple. `type` remembers what
// the file stored (for `voltex info` and for memory baselines of scalar textures).
#pragma once
#include <optional>

#include <glm/glm.hpp>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace voltex {

enum class VoxelType { U8, I16, U16, F32 };

const char* voxel_type_name(VoxelType t);
std::size_t voxel_type_size(VoxelType t);

struct Volume {
    std::array<uint32_t, 3> dims{0, 0, 0};     // x, y, z; x varies fastest in `values`
    std::array<double, 3> spacing{1, 1, 1};    // voxel size (mm, or relative units)
    std::array<double, 3> origin{0, 0, 0};     // world position of voxel (0,0,0)'s corner
    // Where the file's header puts the grid: voxel index (i, j, k), the centre of voxel
    // (i, j, k), to patient space in mm, LPS (x towards the patient's left, y posterior,
    // z superior, as DICOM). NIfTI's RAS is converted. Empty when the file carries no world
    // frame (raw, TIFF, NIfTI with sform and qform codes 0, NRRD without space directions).
    std::optional<glm::dmat4> index_to_patient;
    VoxelType type = VoxelType::F32;           // type stored in the source file
    std::vector<float> values;                 // dims[0]*dims[1]*dims[2] values
    std::string source;                        // file it came from (for messages)

    std::size_t voxel_count() const {
        return std::size_t(dims[0]) * dims[1] * dims[2];
    }
    float at(uint32_t x, uint32_t y, uint32_t z) const {
        return values[(std::size_t(z) * dims[1] + y) * dims[0] + x];
    }
};

// Largest volume any reader accepts (voxels). Guards allocations against headers that lie:
// 2^31 voxels is 8 GiB of float, far past what one GPU heap holds as RGBA8 anyway.
constexpr std::size_t kMaxVoxels = std::size_t(1) << 31;

// Throws voltex::Error naming `source` if dims are zero, or their product overflows or
// exceeds kMaxVoxels. Every reader calls this before allocating.
void check_dims(const std::array<int64_t, 3>& dims, const std::string& source);

struct ValueRange {
    float min = 0, max = 0;
};
// Finite min/max over all voxels (NaN and Inf skipped).
ValueRange value_range(const Volume& v);

// "256x256x113", for messages.
std::string dims_text(const std::array<int64_t, 3>& dims);
std::string dims_text(const std::array<uint32_t, 3>& dims);

// Throws voltex::Error naming v.source if any voxel is NaN or Inf. Every reader calls this on
// the volume it returns, so nothing downstream has to think about non-finite values.
void check_finite_values(const Volume& v);

}  // namespace voltex
