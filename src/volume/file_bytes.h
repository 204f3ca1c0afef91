// Reading a file's bytes into memory, gunzipping on the way when the content is gzip.
//
// Every call takes a byte limit: the readers know from the header how many bytes they need,
// so a small .gz that inflates to terabytes (or a header that lies) stops at the limit
// instead of exhausting memory. Errors are voltex::Error, "PATH: problem".
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace voltex {

enum class Gunzip {
    Auto,      // gunzip if the content starts with the gzip magic (1f 8b), else take it as is
    Never,     // bytes exactly as stored
    Required,  // content must be gzip; anything else is an error
};

struct BytesPrefix {
    std::vector<uint8_t> bytes;  // at most the requested limit
    bool more_follows = false;   // the content goes on past the limit
};

// The first `max_bytes` bytes of the file's content (after gunzip, as `mode` says) and whether
// more follow. `start` stored bytes are skipped first (before gunzip: an attached NRRD header
// precedes its gzip stream). Throws for a missing or unreadable file and for corrupt or
// truncated gzip data (within the part that was read).
BytesPrefix read_file_prefix(const std::string& path, std::size_t max_bytes,
                             Gunzip mode = Gunzip::Auto, uint64_t start = 0);

// Exactly the `total` bytes a header describes, no fewer (a truncated file) and no more (a
// header or options that do not match the file): `what` says what needs them ("vox_offset
// 352 + dims 256x256x128 of uint8"), `holder` what holds them ("file", "data"), `longer` what a
// longer content means. Throws voltex::Error naming `path` otherwise.
BytesPrefix read_exact_content(const std::string& path, std::size_t total, Gunzip mode, uint64_t start,
                               const std::string& what, const std::string& holder, const std::string& longer);

// The whole content; throws if it is longer than `max_bytes`.
std::vector<uint8_t> read_file_bytes(const std::string& path, std::size_t max_bytes,
                                     Gunzip mode = Gunzip::Auto);

// Which inflater gunzips. Auto: libdeflate (whole buffers, about 2x zlib's speed, see
// docs/benchmarks.md) where the gzip trailer's size fits the limit, zlib's streaming inflate
// for everything else (content past the limit, members of more than 4 GiB, corrupt data,
// whose messages zlib words with the byte position). Zlib: zlib only, for benchmarks.
enum class Inflater { Auto, Zlib };

// Gunzips an in-memory gzip stream (one or more concatenated members) up to `max_bytes` of
// output. `source` names the data in messages.
BytesPrefix gunzip_prefix(std::span<const uint8_t> gz, std::size_t max_bytes,
                          const std::string& source, Inflater inflater = Inflater::Auto);

bool starts_with_gzip_magic(std::span<const uint8_t> bytes);

}  // namespace voltex
