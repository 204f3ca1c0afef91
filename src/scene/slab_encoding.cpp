#include "scene/slab_encoding.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "classify/classify.h"
#include "codec/bc3_block.h"
#include "codec/bc4_block.h"
#include "codec/texture_sink.h"
#include "util/huge_pages.h"

namespace voltex {
namespace {

// Runs make(slab, on_chunk, dst) for every slab of whole z slices of `r`, which writes the
// slab's bytes at dst and says false if cancelled; progress counts slices. dst is the slab's
// place in the texture returned, or, with a sink, the room the sink gives for the slab (the
// texture returned then holds no bytes: they are the sink's, begun and put but not ended).
template <typename Make>
std::optional<EncodedTexture> by_slabs(const Region& r, Encoding e, std::size_t slab_voxels, WorkerPool& pool,
                                       const CancelToken* cancel, const ProgressFn& progress, TextureSink* sink,
                                       const std::string& purpose, Make make) {
    EncodedTexture t;
    t.encoding = e;
    t.dims = r.dims;
    if (sink) sink->begin(e, r.dims, purpose);
    else resize_huge(t.bytes, encoded_size(e, r.dims), &pool);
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
        uint8_t* dst = sink ? sink->room(z, slab.dims[2], slice_bytes * slab.dims[2])
                            : t.bytes.data() + std::size_t(z) * slice_bytes;
        if (!make(slab, on_chunk, dst) || (cancel && cancel->is_cancelled())) {
            if (sink) sink->drop();
            return std::nullopt;
        }
        if (sink) sink->put();
    }
    return t;  // a sink's texture stays begun: the caller ends or drops it
}

// The 8-bit values of bc4's slabs, kept from brick to brick on each thread that encodes (a
// slab's voxels: kSlabVoxels bytes, or one slice where a slice holds more): a fresh buffer a
// brick cost its page faults and a memset on the calling thread while the pool waited.
std::vector<uint8_t>& slab_values() {
    thread_local std::vector<uint8_t> values;
    return values;
}

// A slab's texture into its place.
bool place(const std::optional<EncodedTexture>& part, uint8_t* dst) {
    if (!part) return false;
    std::memcpy(dst, part->bytes.data(), part->bytes.size());
    return true;
}

}  // namespace

std::optional<EncodedTexture> encode_scalar_region(const Volume& v, const Region& r, const ScalarWindow& w,
                                                   Encoding e, Bc3Quality q, WorkerPool& pool,
                                                   const CancelToken* cancel, const ProgressFn& progress,
                                                   TextureSink* sink, const std::string& purpose,
                                                   std::size_t slab_voxels) {
    if (e == Encoding::R16)
        return by_slabs(r, e, slab_voxels, pool, cancel, progress, sink, purpose, [&](const Region& slab, const ProgressFn& on_chunk, uint8_t* dst) {
            return place(encode_scalar_texture(quantise_region(v, slab, w, pool), e, q, pool, cancel, on_chunk), dst);
        });
    if (e != Encoding::R8 && e != Encoding::Bc4)
        throw std::invalid_argument(std::string("encode_scalar_region: ") + encoding_name(e) + " is not r8, r16 or bc4");
    // r8 and bc4 keep 8 bits: quantised straight to them (r8: into the texture itself), with
    // no 16-bit copy, one buffer for all of bc4's slabs and no copy of a slab's blocks.
    std::vector<uint8_t>& values = slab_values();
    return by_slabs(r, e, slab_voxels, pool, cancel, progress, sink, purpose, [&](const Region& slab, const ProgressFn& on_chunk, uint8_t* dst) {
        const std::size_t n = std::size_t(slab.dims[0]) * slab.dims[1] * slab.dims[2];
        if (e == Encoding::R8) {
            quantise_region_8bit(v, slab, w, pool, dst);
            if (on_chunk) on_chunk(1, 1);
            return !(cancel && cancel->is_cancelled());
        }
        if (values.size() < n) resize_huge(values, n, &pool);
        quantise_region_8bit(v, slab, w, pool, values.data());
        return encode_bc4_bytes(values.data(), slab.dims, q, pool, dst, nullptr, cancel, on_chunk);
    });
}

std::optional<EncodedTexture> encode_gradient_region(const Volume& v, const Region& r, const ScalarWindow& w,
                                                     ValueRange range, double gradient_scale, Bc3Quality q,
                                                     WorkerPool& pool, const CancelToken* cancel,
                                                     const ProgressFn& progress, TextureSink* sink,
                                                     const std::string& purpose, std::size_t slab_voxels) {
    return by_slabs(r, Encoding::Bc3Gradient, slab_voxels, pool, cancel, progress, sink, purpose,
                    [&](const Region& slab, const ProgressFn& on_chunk, uint8_t* dst) {
                        return encode_bc3_volume(gradient_texels(v, slab, w, range, gradient_scale, pool), q, pool,
                                                 dst, nullptr, cancel, on_chunk);
                    });
}

std::optional<EncodedTexture> encode_classified_region(const Volume& v, const Region& r, const TransferFunction& tf,
                                                       ValueRange range, Encoding e, Bc3Quality q, WorkerPool& pool,
                                                       bool* shown, const CancelToken* cancel, const ProgressFn& progress,
                                                       TextureSink* sink, const std::string& purpose,
                                                       std::size_t slab_voxels) {
    if (e != Encoding::Rgba8 && e != Encoding::Bc3)
        throw std::invalid_argument(std::string("encode_classified_region: ") + encoding_name(e) +
                                    " is not pre-classified");
    bool any = false;
    // One set of slab buffers for every slab.
    StraightScratch scratch;
    RgbaVolume premultiplied;
    std::optional<EncodedTexture> t =
        by_slabs(r, e, slab_voxels, pool, cancel, progress, sink, purpose, [&](const Region& slab, const ProgressFn& on_chunk, uint8_t* dst) {
            if (e == Encoding::Rgba8) classify_region_into(v, slab, tf, range, pool, premultiplied);
            const RgbaVolume& texels =
                e == Encoding::Bc3 ? classify_straight_region(v, slab, tf, range, pool, scratch) : premultiplied;
            for (std::size_t i = 3; i < texels.rgba.size() && !any; i += 4) any = texels.rgba[i] != 0;
            if (e == Encoding::Rgba8) {  // the texels are the texture's bytes
                std::memcpy(dst, texels.rgba.data(), texels.rgba.size());
                if (on_chunk) on_chunk(1, 1);
                return !(cancel && cancel->is_cancelled());
            }
            return encode_bc3_volume(texels, q, pool, dst, nullptr, cancel, on_chunk);
        });
    if (shown) *shown = any;
    return t;
}

}  // namespace voltex
