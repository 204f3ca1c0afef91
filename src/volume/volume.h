// Volume: a scalar 3D grid as read from a file, before any transfer function.
//
// Samples stay in the file's own type (u8, i8, u16, i16 or f32), so a u8 MRI costs one byte a
// voxel on the host and a 16-bit CT two, not the four of a float copy. A file's rescale
// (NIfTI scl_slope/scl_inter, DICOM RescaleSlope/Intercept, a scene's "rescale") is kept as a
// transform beside the samples: value = slope * stored + intercept. Code that needs values
// reads them through `value`/`at` (any type) or visits the typed samples (hot loops, with
// exact lookup tables for the integer types).
#pragma once
#include <glm/glm.hpp>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace voltex {

// In the order of VoxelSamples' alternatives.
enum class VoxelType { U8, I8, U16, I16, F32 };

const char* voxel_type_name(VoxelType t);
std::size_t voxel_type_size(VoxelType t);

// One vector per stored type; the alternative's index is the VoxelType.
using VoxelSamples = std::variant<std::vector<uint8_t>, std::vector<int8_t>, std::vector<uint16_t>,
                                  std::vector<int16_t>, std::vector<float>>;

struct Rescale {
    double slope = 1, intercept = 0;
    bool identity() const { return slope == 1 && intercept == 0; }
    double apply(double stored) const { return slope * stored + intercept; }
    // The value of a stored sample as a float, what Volume::rescaled gives; hot loops call it
    // on a copy of the volume's rescale.
    float value_of(double stored) const { return identity() ? float(stored) : float(apply(stored)); }
};

struct Volume {
    std::array<uint32_t, 3> dims{0, 0, 0};     // x, y, z; x varies fastest in `samples`
    std::array<double, 3> spacing{1, 1, 1};    // voxel size (mm, or relative units)
    std::array<double, 3> origin{0, 0, 0};     // world position of voxel (0,0,0)'s corner
    // Where the file's header puts the grid: voxel index (i, j, k), the centre of voxel
    // (i, j, k), to patient space in mm, LPS (x towards the patient's left, y posterior,
    // z superior, as DICOM). NIfTI's RAS is converted. Empty when the file carries no world
    // frame (raw, TIFF, NIfTI with sform and qform codes 0, NRRD without space directions).
    std::optional<glm::dmat4> index_to_patient;
    VoxelSamples samples = std::vector<float>{};  // dims[0]*dims[1]*dims[2] stored samples
    Rescale rescale;                              // value = slope * stored + intercept
    std::string source;                           // file it came from (for messages)

    VoxelType type() const { return VoxelType(samples.index()); }
    std::size_t voxel_count() const {
        return std::size_t(dims[0]) * dims[1] * dims[2];
    }
    std::size_t sample_count() const {
        return std::visit([](const auto& s) { return s.size(); }, samples);
    }
    bool empty() const { return sample_count() == 0; }
    std::size_t sample_bytes() const { return sample_count() * voxel_type_size(type()); }
    // Voxel i's value, rescale applied.
    float value(std::size_t i) const {
        return std::visit([&](const auto& s) { return rescaled(double(s[i])); }, samples);
    }
    float at(uint32_t x, uint32_t y, uint32_t z) const {
        return value((std::size_t(z) * dims[1] + y) * dims[0] + x);
    }
    float rescaled(double stored) const { return rescale.value_of(stored); }
    // The samples of an f32 volume, writable (phantoms, tests); throws voltex::Error for
    // another type.
    std::vector<float>& f32();
};

class WorkerPool;

// Zeroed samples of `type` for every voxel of v.dims (readers decode into them); with a pool,
// the fresh pages are first touched on its threads (util/huge_pages.h).
void allocate_samples(Volume& v, VoxelType type, WorkerPool* pool = nullptr);

// A volume of `type` holding `values` (rounded half away from zero and clamped for the integer
// types), with no rescale.
Volume volume_of(std::array<uint32_t, 3> dims, VoxelType type, std::span<const float> values);

// Every voxel's value, rescale applied: a float per voxel, for tools and tests, never for the
// prepare path.
std::vector<float> values_of(const Volume& v);

// Calls f(value) for every voxel in order, rescale applied, with one type dispatch for the
// whole run.
template <typename F>
void for_each_value(const Volume& v, F&& f) {
    std::visit(
        [&](const auto& s) {
            if (v.rescale.identity())
                for (auto x : s) f(float(x));
            else
                for (auto x : s) f(float(v.rescale.apply(double(x))));
        },
        v.samples);
}

// Rounds and clamps `x` to what `type` stores (f32: unchanged).
float representable(float x, VoxelType type);

// The nearest value of T to a finite x: clamped to T's range, rounded half away from zero
// (std::round), inline and without a library call: in double x + 0.5 is exact, and truncation
// (one instruction) of a non-negative value is its floor. Resampling a 1024^3 CT rounds a
// billion samples. representable() is this for a type named at run time. (A double needs
// util/rounding.h's round_half_away instead, which resampling measured 25% slower.)
template <typename T>
T representable_as(float x) {
    if constexpr (std::is_floating_point_v<T>) {
        return x;
    } else {
        const double d = std::clamp(double(x), double(std::numeric_limits<T>::min()), double(std::numeric_limits<T>::max()));
        return T(d >= 0 ? int64_t(d + 0.5) : -int64_t(-d + 0.5));
    }
}

// Largest volume any reader accepts (voxels). Guards allocations against headers that lie:
// 2^31 voxels is 4 GiB of 16-bit samples, far past what one GPU heap holds as RGBA8 anyway.
constexpr std::size_t kMaxVoxels = std::size_t(1) << 31;

// Throws voltex::Error naming `source` if dims are zero, or their product overflows or
// exceeds kMaxVoxels. Every reader calls this before allocating.
void check_dims(const std::array<int64_t, 3>& dims, const std::string& source);

struct ValueRange {
    float min = 0, max = 0;
};

// A box of voxels: its first voxel and its size.
struct Region {
    std::array<uint32_t, 3> origin{0, 0, 0}, dims{0, 0, 0};
};

// Finite minimum and maximum of the values (rescale applied) in the region (NaN and Inf
// skipped; an empty region or one with no finite value gives {0, 0}). With a pool, rows are
// shared among its threads; the result is the same whatever the thread count.
ValueRange region_range(const Volume& v, const Region& r, WorkerPool* pool = nullptr);
// The same of the stored samples, before the rescale; std::nullopt for an empty region or one
// with no finite value.
std::optional<ValueRange> stored_range(const Volume& v, const Region& r, WorkerPool* pool = nullptr);
// The same over all voxels.
ValueRange value_range(const Volume& v, WorkerPool* pool = nullptr);

// "256x256x113", for messages.
std::string dims_text(const std::array<int64_t, 3>& dims);
std::string dims_text(const std::array<uint32_t, 3>& dims);

// Throws voltex::Error naming v.source if any voxel is NaN or Inf. Every reader calls this on
// the volume it returns, so nothing downstream has to think about non-finite values. An
// integer volume is read only where a rescale takes its type's ends past float's range, and
// then on the pool's threads when one is given.
void check_finite_values(const Volume& v, WorkerPool* pool = nullptr);

}  // namespace voltex
