// KTX 2.0 files of encoded volume textures: one mip level, one face, no array layers, no
// supercompression. vkFormat of the encoding (texture_upload.h: 37 R8G8B8A8_UNORM, 137
// BC3_UNORM_BLOCK, 9 R8_UNORM, 70 R16_UNORM, 139 BC4_UNORM_BLOCK), pixelWidth/Height/Depth =
// the texture's dims, a Basic Data Format Descriptor (premultiplied flag on pre-classified
// colour), and key/value data, among it "voltex.encoding" (bc3 and bc3-gradient share a
// vkFormat).
#pragma once
#include <map>
#include <string>

#include "codec/texture_encoding.h"

namespace voltex {

// Writes `t` to `path` atomically (temporary file beside it, then rename). The key/value
// data holds "KTXwriter" = "voltex <version>" and `key_values` (keys non-empty, no NUL;
// values are stored as NUL-terminated strings). Throws voltex::Error("PATH: problem").
void write_ktx2(const EncodedTexture& t, const std::string& path,
                const std::map<std::string, std::string>& key_values = {});

// A file as write_ktx2 writes it (with any key/value entries, and whether its data format
// descriptor marks the colour premultiplied: rgba8 always, bc3 in files of voltex before bc3
// held straight colour). Everything is checked against the file's real length before use;
// any problem throws voltex::Error("PATH: problem").
EncodedTexture read_ktx2(const std::string& path, std::map<std::string, std::string>* key_values = nullptr,
                         bool* premultiplied = nullptr);

}  // namespace voltex
