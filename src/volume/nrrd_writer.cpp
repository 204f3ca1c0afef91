// NRRD writing: text header, then the samples encoded chunk by chunk (optionally deflated),
// so that memory stays at the volume plus a small buffer.
#include "volume/nrrd_writer.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <vector>

#include "util/atomic_file.h"
#include "util/error.h"

namespace voltex {
namespace {

constexpr std::size_t kChunkSamples = std::size_t(1) << 18;

const char* nrrd_type_name(VoxelType t) {
    switch (t) {
        case VoxelType::U8: return "uchar";
        case VoxelType::I8: return "signed char";
        case VoxelType::I16: return "short";
        case VoxelType::U16: return "ushort";
        case VoxelType::F32: return "float";
    }
    return "?";
}

// Shortest text that reads back as the same double.
std::string number(double x) {
    char buf[32];
    const auto result = std::to_chars(buf, buf + sizeof(buf), x);
    return std::string(buf, result.ptr);
}

// NRRD has no rescale field: a rescaled volume is written as its float values.
VoxelType written_type(const Volume& v) { return v.rescale.identity() ? v.type() : VoxelType::F32; }

// Little-endian bytes of samples [begin, begin + n) as written_type(v).
void encode_samples(const Volume& v, std::size_t begin, std::size_t n, std::vector<uint8_t>& out) {
    out.resize(n * voxel_type_size(written_type(v)));
    uint8_t* p = out.data();
    auto put = [&](auto x) {
        using T = decltype(x);
        std::array<uint8_t, sizeof(T)> b;
        std::memcpy(b.data(), &x, sizeof(T));
        if constexpr (std::endian::native == std::endian::big) std::reverse(b.begin(), b.end());
        std::memcpy(p, b.data(), sizeof(T));
        p += sizeof(T);
    };
    if (!v.rescale.identity()) {
        for (std::size_t i = begin; i < begin + n; ++i) put(v.value(i));
        return;
    }
    std::visit(
        [&](const auto& s) {
            for (std::size_t i = begin; i < begin + n; ++i) put(s[i]);
        },
        v.samples);
}

struct DeflateGuard {
    z_stream* zs;
    ~DeflateGuard() { deflateEnd(zs); }
};

void write_raw_samples(const Volume& v, std::ostream& out) {
    std::vector<uint8_t> chunk;
    const std::size_t count = v.sample_count();
    for (std::size_t begin = 0; begin < count; begin += kChunkSamples) {
        encode_samples(v, begin, std::min(kChunkSamples, count - begin), chunk);
        out.write(reinterpret_cast<const char*>(chunk.data()),
                  static_cast<std::streamsize>(chunk.size()));
    }
}

void write_gzip_samples(const Volume& v, std::ostream& out, const std::string& path) {
    z_stream zs{};
    if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) !=
        Z_OK) {  // 15 + 16: a gzip wrapper, as NRRD's "encoding: gzip" means
        throw file_error(path, "cannot start the gzip encoder (out of memory?)");
    }
    DeflateGuard guard{&zs};
    std::vector<uint8_t> chunk;
    std::vector<uint8_t> packed(std::size_t(1) << 20);
    const std::size_t count = v.sample_count();
    std::size_t begin = 0;
    bool last = false;
    while (!last) {
        const std::size_t n = std::min(kChunkSamples, count - begin);
        encode_samples(v, begin, n, chunk);
        begin += n;
        last = begin == count;
        zs.next_in = chunk.data();
        zs.avail_in = static_cast<uInt>(chunk.size());
        // Drain until zlib has taken the whole chunk (and, at the end, closed the stream).
        int ret = Z_OK;
        do {
            zs.next_out = packed.data();
            zs.avail_out = static_cast<uInt>(packed.size());
            ret = deflate(&zs, last ? Z_FINISH : Z_NO_FLUSH);
            if (ret == Z_STREAM_ERROR) throw file_error(path, "gzip encoder failed");
            out.write(reinterpret_cast<const char*>(packed.data()),
                      static_cast<std::streamsize>(packed.size() - zs.avail_out));
        } while (zs.avail_out == 0 || (last && ret != Z_STREAM_END));
    }
}

}  // namespace

void write_nrrd(const Volume& v, const std::string& path, bool gzip) {
    if (v.voxel_count() == 0 || v.sample_count() != v.voxel_count()) {
        throw file_error(path, "cannot write a volume of dims " + dims_text(v.dims) + " with " +
                                   std::to_string(v.sample_count()) + " values");
    }
    std::string header = "NRRD0004\n# written by voltex\n";
    header += std::string("type: ") + nrrd_type_name(written_type(v)) + "\n";
    header += "dimension: 3\nspace dimension: 3\n";
    header += "sizes: " + std::to_string(v.dims[0]) + " " + std::to_string(v.dims[1]) + " " +
              std::to_string(v.dims[2]) + "\n";
    const auto& s = v.spacing;
    header += "space directions: (" + number(s[0]) + ",0,0) (0," + number(s[1]) + ",0) (0,0," +
              number(s[2]) + ")\n";
    header += "kinds: domain domain domain\n";
    header += "endian: little\n";
    header += std::string("encoding: ") + (gzip ? "gzip" : "raw") + "\n";
    header += "space origin: (" + number(v.origin[0] + 0.5 * s[0]) + "," +
              number(v.origin[1] + 0.5 * s[1]) + "," + number(v.origin[2] + 0.5 * s[2]) + ")\n";
    header += "\n";

    write_file_atomically(path, [&](std::ostream& out) {
        out.write(header.data(), static_cast<std::streamsize>(header.size()));
        if (gzip) {
            write_gzip_samples(v, out, path);
        } else {
            write_raw_samples(v, out);
        }
    });
}

}  // namespace voltex
