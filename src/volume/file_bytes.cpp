// File content into memory: gzip content through libdeflate when it can take it whole, else
// a streaming zlib inflate loop.
#include "volume/file_bytes.h"

#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <system_error>
#include <utility>

#include "util/error.h"
#include "util/huge_pages.h"

namespace voltex {
namespace {

// zlib counts in 32-bit uInt; feed it at most this much at a time.
constexpr std::size_t kZlibStep = std::size_t(1) << 30;
constexpr std::size_t kFileChunk = std::size_t(1) << 20;

// Next piece of compressed input; an empty span means the input is over.
using ChunkSource = std::function<std::span<const uint8_t>()>;

struct InflateGuard {
    z_stream* zs;
    ~InflateGuard() { inflateEnd(zs); }
};

// Inflates one or more concatenated gzip members (what `gzip` and `cat a.gz b.gz` produce)
// until the input ends or `max_bytes` + 1 bytes came out (the extra byte only says "more").
BytesPrefix inflate_gzip(const ChunkSource& next_input, std::size_t max_bytes,
                         const std::string& source) {
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 16) != Z_OK) {  // 15 + 16: a gzip wrapper, not zlib or raw
        throw file_error(source, "cannot start the gzip decoder (out of memory?)");
    }
    InflateGuard guard{&zs};

    const std::size_t cap =
        max_bytes == std::numeric_limits<std::size_t>::max() ? max_bytes : max_bytes + 1;
    BytesPrefix out;
    std::size_t produced = 0;
    uint64_t fed = 0;  // compressed bytes handed to zlib, for messages

    std::span<const uint8_t> chunk;
    std::size_t chunk_pos = 0;
    bool input_done = false;
    auto refill = [&] {
        while (zs.avail_in == 0 && !input_done) {
            if (chunk_pos == chunk.size()) {
                chunk = next_input();
                chunk_pos = 0;
                if (chunk.empty()) {
                    input_done = true;
                    return;
                }
            }
            const std::size_t n = std::min(chunk.size() - chunk_pos, kZlibStep);
            zs.next_in = const_cast<Bytef*>(chunk.data() + chunk_pos);  // zlib never writes it
            zs.avail_in = static_cast<uInt>(n);
            chunk_pos += n;
            fed += n;
        }
    };

    int ret = Z_OK;
    for (;;) {
        refill();
        if (ret == Z_STREAM_END) {
            if (zs.avail_in == 0 && input_done) break;  // clean end after the last member
            inflateReset(&zs);                          // another member follows
        }
        if (produced == out.bytes.size()) {
            if (produced == cap) {
                out.more_follows = true;
                break;
            }
            // Grow geometrically, never past the cap: memory follows real output, not claims.
            const std::size_t grown = std::max<std::size_t>(produced * 2, kFileChunk);
            resize_huge(out.bytes, std::min(cap, grown));
        }
        const std::size_t space = std::min(out.bytes.size() - produced, kZlibStep);
        zs.next_out = out.bytes.data() + produced;
        zs.avail_out = static_cast<uInt>(space);
        ret = inflate(&zs, Z_NO_FLUSH);
        produced += space - zs.avail_out;
        if (ret == Z_OK || ret == Z_STREAM_END) continue;
        if (ret == Z_BUF_ERROR) {
            // No progress possible. With output space left that means the input ran out
            // in the middle of a member.
            if (zs.avail_in == 0 && input_done) {
                const uint64_t used = fed - zs.avail_in;
                throw file_error(source, "truncated gzip stream: the data ends after " +
                                             std::to_string(used) + " compressed bytes");
            }
            continue;
        }
        const std::string why = zs.msg ? zs.msg : "error " + std::to_string(ret);
        throw file_error(source, "corrupt gzip data (zlib: " + why + ") near compressed byte " +
                                     std::to_string(fed - zs.avail_in));
    }
    if (out.more_follows) {
        produced = max_bytes;
    }
    out.bytes.resize(produced);
    out.bytes.shrink_to_fit();
    return out;
}

// libdeflate inflates whole members into a buffer it must be given up front. The buffer is
// sized from the gzip trailer (ISIZE: the last member's size mod 2^32), never past the limit,
// so memory follows the data, not a header's claim. Empty when libdeflate cannot settle it:
// output past the limit or past the buffer (a member of 4 GiB or more, or members before the
// last), or bad data; zlib then gives the prefix or the exact error.
std::optional<BytesPrefix> inflate_whole(std::span<const uint8_t> gz, std::size_t max_bytes) {
    if (gz.size() < 18) return std::nullopt;  // smaller than any gzip member
    const uint8_t* t = gz.data() + gz.size() - 4;
    const std::size_t isize = std::size_t(t[0]) | std::size_t(t[1]) << 8 | std::size_t(t[2]) << 16 |
                              std::size_t(t[3]) << 24;
    if (isize > max_bytes) return std::nullopt;  // past the limit: zlib stops at it
    // DEFLATE expands at most 1032:1; a trailer claiming more lies, and must not size a buffer
    // (a 1 KiB file claiming 900 MB): zlib, which grows with the real output, reports it.
    if (isize / 1032 > gz.size()) return std::nullopt;
    struct Freer {
        void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
    };
    std::unique_ptr<libdeflate_decompressor, Freer> d(libdeflate_alloc_decompressor());
    if (!d) return std::nullopt;
    BytesPrefix out;
    resize_huge(out.bytes, isize);
    std::size_t in_pos = 0, out_pos = 0;
    while (in_pos < gz.size()) {
        std::size_t used_in = 0, made = 0;
        const libdeflate_result r =
            libdeflate_gzip_decompress_ex(d.get(), gz.data() + in_pos, gz.size() - in_pos, out.bytes.data() + out_pos,
                                          out.bytes.size() - out_pos, &used_in, &made);
        if (r != LIBDEFLATE_SUCCESS) return std::nullopt;
        in_pos += used_in;
        out_pos += made;
    }
    if (out_pos != out.bytes.size()) return std::nullopt;  // the trailer did not describe it all
    return out;
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

FilePtr open_for_reading(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        throw file_error(path, "is a directory, not a file");
    }
    FilePtr f(std::fopen(path.c_str(), "rb"));
    if (!f) {
        throw file_error(path, "cannot open: " + std::generic_category().message(errno));
    }
    return f;
}

// Reads up to `n` bytes; fewer only at end of file.
std::size_t read_some(std::FILE* f, uint8_t* dst, std::size_t n, const std::string& path) {
    const std::size_t got = std::fread(dst, 1, n, f);
    if (got < n && std::ferror(f)) {
        throw file_error(path, "read error: " + std::generic_category().message(errno));
    }
    return got;
}

}  // namespace

bool starts_with_gzip_magic(std::span<const uint8_t> bytes) {
    return bytes.size() >= 2 && bytes[0] == 0x1f && bytes[1] == 0x8b;
}

BytesPrefix gunzip_prefix(std::span<const uint8_t> gz, std::size_t max_bytes,
                          const std::string& source, Inflater inflater) {
    if (inflater == Inflater::Auto)
        if (std::optional<BytesPrefix> fast = inflate_whole(gz, max_bytes)) return std::move(*fast);
    bool given = false;
    ChunkSource whole = [&]() -> std::span<const uint8_t> {
        if (given) return {};
        given = true;
        return gz;
    };
    return inflate_gzip(whole, max_bytes, source);
}

BytesPrefix read_file_prefix(const std::string& path, std::size_t max_bytes, Gunzip mode,
                             uint64_t start) {
    FilePtr f = open_for_reading(path);
    std::error_code ec;
    const auto file_size = std::filesystem::file_size(path, ec);
    if (start > 0) {
        if (!ec && start > file_size) {
            throw file_error(path, "truncated file: it holds " + std::to_string(file_size) +
                                       " bytes, the data should start at byte " +
                                       std::to_string(start));
        }
        if (start > uint64_t(std::numeric_limits<long>::max()) ||
            std::fseek(f.get(), static_cast<long>(start), SEEK_SET) != 0) {
            throw file_error(path, "cannot seek to byte " + std::to_string(start));
        }
    }

    uint8_t magic[2] = {0, 0};
    const std::size_t magic_len = read_some(f.get(), magic, 2, path);
    const bool is_gzip = starts_with_gzip_magic({magic, magic_len});
    if (mode == Gunzip::Required && !is_gzip) {
        throw file_error(path, "not gzip data (the content does not start with 1f 8b)");
    }

    if (is_gzip && mode != Gunzip::Never) {
        // A file of known size is read whole (its real bytes, not a claim) and inflated in
        // one piece; a stream of unknown size is inflated as it comes.
        if (!ec && file_size >= start + magic_len) {
            std::vector<uint8_t> gz;
            resize_huge(gz, static_cast<std::size_t>(file_size - start));
            std::copy(magic, magic + magic_len, gz.begin());
            const std::size_t got = magic_len + read_some(f.get(), gz.data() + magic_len, gz.size() - magic_len, path);
            gz.resize(got);
            return gunzip_prefix(gz, max_bytes, path);
        }
        std::vector<uint8_t> buffer(kFileChunk);
        bool first = true;
        ChunkSource from_file = [&]() -> std::span<const uint8_t> {
            std::size_t n = 0;
            if (first) {  // the magic bytes were already read
                first = false;
                std::copy(magic, magic + magic_len, buffer.begin());
                n = magic_len;
            }
            n += read_some(f.get(), buffer.data() + n, buffer.size() - n, path);
            return {buffer.data(), n};
        };
        return inflate_gzip(from_file, max_bytes, path);
    }

    // Plain content: size the buffer from the real file length, never from a caller's guess.
    BytesPrefix out;
    if (!ec) {
        out.bytes.reserve(
            static_cast<std::size_t>(std::min<uintmax_t>(file_size - start, max_bytes)));
        advise_huge_pages(out.bytes.data(), out.bytes.capacity());
    }
    out.bytes.assign(magic, magic + std::min(magic_len, max_bytes));
    if (magic_len > max_bytes) {
        out.more_follows = true;
        return out;
    }
    for (;;) {
        const std::size_t have = out.bytes.size();
        std::size_t want = std::min(kFileChunk, max_bytes - have);
        if (!ec && file_size - start >= have) {
            // No bigger than what the file holds (+1 to see its end): a 300-byte header is not
            // read into a 1 MiB buffer.
            want = static_cast<std::size_t>(std::min<uintmax_t>(want, file_size - start - have + 1));
        }
        if (want == 0) {
            uint8_t probe = 0;
            out.more_follows = read_some(f.get(), &probe, 1, path) == 1;
            break;
        }
        out.bytes.resize(have + want);
        const std::size_t got = read_some(f.get(), out.bytes.data() + have, want, path);
        out.bytes.resize(have + got);
        if (got < want) break;  // end of file
    }
    return out;
}

std::vector<uint8_t> read_file_bytes(const std::string& path, std::size_t max_bytes,
                                     Gunzip mode) {
    BytesPrefix p = read_file_prefix(path, max_bytes, mode);
    if (p.more_follows) {
        throw file_error(path, "content is larger than " + std::to_string(max_bytes) +
                                   " bytes, the most expected here");
    }
    return std::move(p.bytes);
}

BytesPrefix read_exact_content(const std::string& path, std::size_t total, Gunzip mode, uint64_t start,
                               const std::string& what, const std::string& holder, const std::string& longer) {
    BytesPrefix content = read_file_prefix(path, total, mode, start);
    if (content.bytes.size() < total)
        throw file_error(path, "truncated data: " + what + " need " + std::to_string(total) + " bytes, the " + holder +
                                   " holds only " + std::to_string(content.bytes.size()));
    if (content.more_follows)
        throw file_error(path, "the " + holder + " holds more than the " + std::to_string(total) + " bytes that " +
                                   what + " need; " + longer);
    return content;
}

}  // namespace voltex
