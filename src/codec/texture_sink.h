// Where a slab encoder puts a texture's bytes instead of a host texture of its own: the
// encoder asks the sink for room for each slab of whole z slices, writes it, and hands it on.
// A headless render streams them to the device this way (gpu/streamed_upload.h) while the
// encoder makes the next slab, so the whole encoded texture never exists on the host.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "codec/texture_encoding.h"

namespace voltex {

class TextureSink {
public:
    virtual ~TextureSink() = default;
    // A texture of `e` and `dims` begins; `purpose` names it in errors and the memory ledger.
    virtual void begin(Encoding e, const std::array<uint32_t, 3>& dims, const std::string& purpose) = 0;
    // Room for slices [z0, z0 + nz) of the texture begun last (`bytes` of them, slabs in z
    // order), valid until put().
    virtual uint8_t* room(uint32_t z0, uint32_t nz, std::size_t bytes) = 0;
    virtual void put() = 0;   // the room given last is written
    virtual void end() = 0;   // every slab is in: the texture is kept, the next in order
    virtual void drop() = 0;  // the texture begun last is not kept (it shows nothing, or a cancel)
};

}  // namespace voltex
