#include "scene/slab_encoding.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "classify/classify.h"
#include "util/huge_pages.h"

namespace voltex {
namespace {

// Runs make(slab) -> texture for every slab of whole z slices of `r` and copies each into its
// place; progress counts slices.
template <typename Make>
std::optional<EncodedTexture> by_slabs(const Region& r, Encoding e, std::size_t slab_voxels, const CancelToken* cancel,
                                       const ProgressFn& progress, Make make) {
    EncodedTexture t;
    t.encoding = e;
    t.dims = r.dims;
    resize_huge(t.bytes, encoded_size(e, r.dims));
    const std::size_t slice_voxels = std::size_t(r.dims[0]) * r.dims[1];
    const std::size_t slice_bytes = encoded_size(e, {r.dims[0], r.dims[1], 1});
    const uint32_t slices = uint32_t(std::clamp<std::size_t>(slab_voxels / std::max<std::size_t>(1, slice_voxels), 1,
                                                             r.dims[2]));
    for (uint32_t z = 0; z < r.dims[2]; z += slices) {
        Region slab = r;
        slab.origin[2] = r.origin[2] + z;
        slab.dims[2] = std::min(slices, r.dims[2] - z);
        ProgressFn on_chunk;
        if (progress)
            on_chunk = [&](std::size_t d, std::size_t n) {
                // In thousandths of a slice: the callback takes integers.
                progress(std::size_t(z) * 1000 + (n ? d * 1000 * slab.dims[2] / n : 0), std::size_t(r.dims[2]) * 1000);
            };
        std::optional<EncodedTexture> part = make(slab, on_chunk);
        if (!part) return std::nullopt;
        std::memcpy(t.bytes.data() + std::size_t(z) * slice_bytes, part->bytes.data(), part->bytes.size());
        if (cancel && cancel->is_cancelled()) return std::nullopt;
    }
    return t;
}

}  // namespace

std::optional<EncodedTexture> encode_scalar_region(const Volume& v, const Region& r, const ScalarWindow& w,
                                                   Encoding e, Bc3Quality q, WorkerPool& pool,
                                                   const CancelToken* cancel, const ProgressFn& progress,
                                                   std::size_t slab_voxels) {
    return by_slabs(r, e, slab_voxels, cancel, progress, [&](const Region& slab, const ProgressFn& on_chunk) {
        return encode_scalar_texture(quantise_region(v, slab, w, pool), e, q, pool, cancel, on_chunk);
    });
}

std::optional<EncodedTexture> encode_gradient_region(const Volume& v, const Region& r, const ScalarWindow& w,
                                                     ValueRange range, double gradient_scale, Bc3Quality q,
                                                     WorkerPool& pool, const CancelToken* cancel,
                                                     const ProgressFn& progress, std::size_t slab_voxels) {
    return by_slabs(r, Encoding::Bc3Gradient, slab_voxels, cancel, progress,
                    [&](const Region& slab, const ProgressFn& on_chunk) {
                        return encode_texture(gradient_texels(v, slab, w, range, gradient_scale, pool),
                                              Encoding::Bc3Gradient, q, pool, cancel, on_chunk);
                    });
}

std::optional<EncodedTexture> encode_classified_region(const Volume& v, const Region& r, const TransferFunction& tf,
                                                       ValueRange range, Encoding e, Bc3Quality q, WorkerPool& pool,
                                                       bool* shown, const CancelToken* cancel, const ProgressFn& progress,
                                                       std::size_t slab_voxels) {
    if (e != Encoding::Rgba8 && e != Encoding::Bc3)
        throw std::invalid_argument(std::string("encode_classified_region: ") + encoding_name(e) +
                                    " is not pre-classified");
    bool any = false;
    std::optional<EncodedTexture> t =
        by_slabs(r, e, slab_voxels, cancel, progress, [&](const Region& slab, const ProgressFn& on_chunk) {
            const RgbaVolume texels = e == Encoding::Bc3 ? classify_straight_region(v, slab, tf, range, pool)
                                                         : classify_region(v, slab, tf, range, pool);
            for (std::size_t i = 3; i < texels.rgba.size() && !any; i += 4) any = texels.rgba[i] != 0;
            return encode_texture(texels, e, q, pool, cancel, on_chunk);
        });
    if (shown) *shown = any;
    return t;
}

}  // namespace voltex
