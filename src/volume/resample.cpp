// Crop, downsample, resample and type conversion.
#include "volume/resample.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "util/error.h"

namespace voltex {
namespace {

Volume like(const Volume& v, std::array<uint32_t, 3> dims, WorkerPool* pool = nullptr) {
    Volume out;
    out.dims = dims;
    out.spacing = v.spacing;
    out.origin = v.origin;
    out.rescale = v.rescale;
    out.source = v.source;
    allocate_samples(out, v.type(), pool);
    return out;
}

// Calls f(in, out) with the typed samples of `v` and of `out`, which has v's type. Averages and
// interpolants are taken of the stored samples: the rescale is linear, so it commutes with them.
template <typename F>
void with_samples(const Volume& v, Volume& out, F f) {
    std::visit(
        [&](const auto& in) {
            using Samples = std::decay_t<decltype(in)>;
            f(in, std::get<Samples>(out.samples));
        },
        v.samples);
}

void check_input(const Volume& v, const char* operation) {
    if (v.voxel_count() == 0 || v.sample_count() != v.voxel_count()) {
        throw file_error(v.source, std::string(operation) + ": volume of dims " +
                                       dims_text(v.dims) + " has " +
                                       std::to_string(v.sample_count()) + " values");
    }
}

// Where output voxel i of an axis samples the input: lower neighbour, upper neighbour, weight.
struct Tap {
    uint32_t i0, i1;
    double t;
};

std::vector<Tap> taps(uint32_t old_n, uint32_t new_n) {
    std::vector<Tap> out(new_n);
    const double scale = double(old_n) / new_n;
    for (uint32_t i = 0; i < new_n; ++i) {
        const double p = std::clamp((i + 0.5) * scale - 0.5, 0.0, double(old_n - 1));
        const auto i0 = static_cast<uint32_t>(p);
        out[i] = {i0, std::min(i0 + 1, old_n - 1), p - i0};
    }
    return out;
}

}  // namespace

Volume crop(const Volume& v, std::array<uint32_t, 3> begin, std::array<uint32_t, 3> size) {
    check_input(v, "crop");
    for (int a = 0; a < 3; ++a) {
        if (size[a] == 0 || uint64_t(begin[a]) + size[a] > v.dims[a]) {
            throw file_error(v.source, "crop from " + dims_text(begin) + " of size " +
                                           dims_text(size) + " does not fit in dims " +
                                           dims_text(v.dims));
        }
    }
    Volume out = like(v, size);
    for (int a = 0; a < 3; ++a) out.origin[a] += begin[a] * v.spacing[a];
    if (v.index_to_patient)
        out.index_to_patient = *v.index_to_patient * glm::dmat4(glm::dvec4(1, 0, 0, 0), glm::dvec4(0, 1, 0, 0),
                                                                glm::dvec4(0, 0, 1, 0),
                                                                glm::dvec4(begin[0], begin[1], begin[2], 1));
    with_samples(v, out, [&](const auto& in, auto& dst) {
        std::size_t i = 0;
        for (uint32_t z = 0; z < size[2]; ++z) {
            for (uint32_t y = 0; y < size[1]; ++y) {
                const std::size_t row =
                    (std::size_t(begin[2] + z) * v.dims[1] + begin[1] + y) * v.dims[0] + begin[0];
                std::copy_n(in.begin() + static_cast<std::ptrdiff_t>(row), size[0],
                            dst.begin() + static_cast<std::ptrdiff_t>(i));
                i += size[0];
            }
        }
    });
    return out;
}

Volume downsample2(const Volume& v) {
    check_input(v, "downsample2");
    std::array<uint32_t, 3> dims{};
    for (int a = 0; a < 3; ++a) dims[a] = v.dims[a] > 1 ? (v.dims[a] + 1) / 2 : 1;
    Volume out = like(v, dims);
    for (int a = 0; a < 3; ++a) {
        if (v.dims[a] > 1) out.spacing[a] *= 2;
    }
    // New voxel o averages old 2o and 2o + 1: its centre is old index 2o + 1/2.
    if (v.index_to_patient) {
        glm::dmat4 m(1.0);
        for (int a = 0; a < 3; ++a)
            if (v.dims[a] > 1) m[a][a] = 2, m[3][a] = 0.5;
        out.index_to_patient = *v.index_to_patient * m;
    }
    // Input range [first, last] covered by output index o along an axis.
    auto span_of = [&](int a, uint32_t o) {
        if (v.dims[a] == 1) return std::array<uint32_t, 2>{0, 0};
        return std::array<uint32_t, 2>{2 * o, std::min(2 * o + 1, v.dims[a] - 1)};
    };
    with_samples(v, out, [&](const auto& in, auto& dst) {
        using T = typename std::decay_t<decltype(dst)>::value_type;
        auto at = [&](uint32_t x, uint32_t y, uint32_t z) { return in[(std::size_t(z) * v.dims[1] + y) * v.dims[0] + x]; };
        std::size_t i = 0;
        for (uint32_t z = 0; z < dims[2]; ++z) {
            const auto zs = span_of(2, z);
            for (uint32_t y = 0; y < dims[1]; ++y) {
                const auto ys = span_of(1, y);
                for (uint32_t x = 0; x < dims[0]; ++x, ++i) {
                    const auto xs = span_of(0, x);
                    double sum = 0;
                    int count = 0;
                    for (uint32_t zz = zs[0]; zz <= zs[1]; ++zz)
                        for (uint32_t yy = ys[0]; yy <= ys[1]; ++yy)
                            for (uint32_t xx = xs[0]; xx <= xs[1]; ++xx, ++count) sum += at(xx, yy, zz);
                    dst[i] = representable_as<T>(static_cast<float>(sum / count));
                }
            }
        }
    });
    return out;
}

Volume resample_trilinear(const Volume& v, std::array<uint32_t, 3> new_dims, WorkerPool* pool) {
    check_input(v, "resample");
    check_dims({new_dims[0], new_dims[1], new_dims[2]}, v.source + " (resample target)");
    Volume out = like(v, new_dims, pool);
    for (int a = 0; a < 3; ++a) out.spacing[a] = v.spacing[a] * v.dims[a] / new_dims[a];
    // New voxel j samples old index (j + 1/2) * old / new - 1/2 (taps below).
    if (v.index_to_patient) {
        glm::dmat4 m(1.0);
        for (int a = 0; a < 3; ++a) {
            const double s = double(v.dims[a]) / new_dims[a];
            m[a][a] = s;
            m[3][a] = 0.5 * s - 0.5;
        }
        out.index_to_patient = *v.index_to_patient * m;
    }
    const std::vector<Tap> tx = taps(v.dims[0], new_dims[0]);
    const std::vector<Tap> ty = taps(v.dims[1], new_dims[1]);
    const std::vector<Tap> tz = taps(v.dims[2], new_dims[2]);
    auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
    with_samples(v, out, [&](const auto& in, auto& dst) {
        using T = typename std::decay_t<decltype(dst)>::value_type;
        auto row_of = [&](uint32_t y, uint32_t z) { return &in[(std::size_t(z) * v.dims[1] + y) * v.dims[0]]; };
        // One output row (y, z) at a time; rows are independent, so any split gives the same bytes.
        // The four input rows it lies between are blended in y and z once, into `mix`, then
        // each output voxel is one lerp in x: for an upsampling (the 1024^3 benchmark) about a
        // third of the work of eight taps per voxel.
        auto rows = [&](std::size_t begin, std::size_t end) {
            std::vector<double> mix(v.dims[0]);
            for (std::size_t row = begin; row < end; ++row) {
                const Tap& z = tz[row / new_dims[1]];
                const Tap& y = ty[row % new_dims[1]];
                const auto *p00 = row_of(y.i0, z.i0), *p10 = row_of(y.i1, z.i0);
                const auto *p01 = row_of(y.i0, z.i1), *p11 = row_of(y.i1, z.i1);
                for (uint32_t x = 0; x < v.dims[0]; ++x)
                    mix[x] = lerp(lerp(double(p00[x]), double(p10[x]), y.t), lerp(double(p01[x]), double(p11[x]), y.t),
                                  z.t);
                T* out_row = &dst[row * new_dims[0]];
                for (uint32_t i = 0; i < new_dims[0]; ++i) {
                    const Tap& x = tx[i];
                    out_row[i] = representable_as<T>(static_cast<float>(lerp(mix[x.i0], mix[x.i1], x.t)));
                }
            }
        };
        const std::size_t row_count = std::size_t(new_dims[1]) * new_dims[2];
        if (pool) pool->parallel_for(row_count, 64, rows);
        else rows(0, row_count);
    });
    return out;
}

Volume convert_type(const Volume& v, VoxelType type) {
    Volume out = volume_of(v.dims, type, values_of(v));
    out.spacing = v.spacing;
    out.origin = v.origin;
    out.index_to_patient = v.index_to_patient;
    out.source = v.source;
    return out;
}

}  // namespace voltex
