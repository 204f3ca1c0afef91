// On-disk cache of encoded textures (KTX2 files), so a volume seen again with the same
// transfer function and encoder settings is not encoded again. Entries are keyed by a hash
// of everything that decides the bytes (source file identity, TF, rescale, resampling,
// brick, encoding, quality) and carry a checksum of their payload: a corrupt or truncated
// entry is detected, reported and rebuilt, never used. Off unless a folder is given
// (`--cache DIR`): voltex writes nothing the user did not ask for.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "codec/texture_encoding.h"

namespace voltex {

// 64-bit FNV-1a, as 16 hex digits.
std::string hash_hex(const std::string& text);
uint64_t fnv1a64(const uint8_t* data, std::size_t n, uint64_t seed = 0xcbf29ce484222325ull);

// "path|size|mtime" of a file: enough to notice that it changed.
std::string file_identity(const std::string& path);

struct CacheResult {
    std::optional<EncodedTexture> texture;
    std::string problem;  // why an existing entry was not used (corrupt, wrong shape), if so
};

// The entry for `key`, if present, intact, and of the expected encoding and dims.
CacheResult cache_load(const std::string& dir, const std::string& key, Encoding e,
                       const std::array<uint32_t, 3>& dims);

// Writes the entry atomically; creates `dir` if needed.
void cache_store(const std::string& dir, const std::string& key, const EncodedTexture& t);

std::string cache_entry_path(const std::string& dir, const std::string& key);

}  // namespace voltex
