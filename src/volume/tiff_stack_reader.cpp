// TIFF stacks with libtiff: list and order the files, check every page's tags, decode rows or
// tiles into the volume.
#include "volume/tiff_stack_reader.h"

#include <tiffio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include "util/error.h"
#include "volume/decode_limits.h"
#include "volume/file_bytes.h"
#include "volume/folder_files.h"

namespace fs = std::filesystem;

namespace voltex {
namespace {

// libtiff refuses any single allocation above this (strip and tile buffers, tag arrays); real
// strips and tiles are far smaller, a lying header is not.
constexpr tmsize_t kMaxLibtiffAlloc = tmsize_t(256) << 20;

// libtiff's last error message for this file, instead of its default print to stderr.
struct Messages {
    std::string error;
};

int on_error(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
    char text[512];
    std::vsnprintf(text, sizeof text, fmt, ap);
    auto* m = static_cast<Messages*>(user);
    m->error = std::string(module ? module : "libtiff") + ": " + text;
    return 1;  // handled: libtiff prints nothing
}

int on_warning(TIFF*, void*, const char*, const char*, va_list) {
    return 1;  // unknown tags and the like: nothing voltex uses
}

struct TiffCloser {
    void operator()(TIFF* t) const { TIFFClose(t); }
};
using TiffPtr = std::unique_ptr<TIFF, TiffCloser>;

struct OptionsFree {
    void operator()(TIFFOpenOptions* o) const { TIFFOpenOptionsFree(o); }
};

std::unique_ptr<TIFFOpenOptions, OptionsFree> open_options(Messages& messages) {
    std::unique_ptr<TIFFOpenOptions, OptionsFree> o(TIFFOpenOptionsAlloc());
    if (!o) throw Error("libtiff: out of memory");
    TIFFOpenOptionsSetMaxSingleMemAlloc(o.get(), kMaxLibtiffAlloc);
    TIFFOpenOptionsSetErrorHandlerExtR(o.get(), on_error, &messages);
    TIFFOpenOptionsSetWarningHandlerExtR(o.get(), on_warning, nullptr);
    return o;
}

// Bytes in memory as a read-only libtiff file.
struct MemoryFile {
    std::span<const uint8_t> bytes;
    uint64_t pos = 0;
};

tmsize_t memory_read(thandle_t h, void* buf, tmsize_t n) {
    auto* m = static_cast<MemoryFile*>(h);
    if (n <= 0 || m->pos >= m->bytes.size()) return 0;
    const uint64_t count = std::min<uint64_t>(uint64_t(n), m->bytes.size() - m->pos);
    std::memcpy(buf, m->bytes.data() + m->pos, count);
    m->pos += count;
    return tmsize_t(count);
}
tmsize_t memory_write(thandle_t, void*, tmsize_t) { return -1; }
toff_t memory_seek(thandle_t h, toff_t off, int whence) {
    auto* m = static_cast<MemoryFile*>(h);
    uint64_t base = 0;
    if (whence == SEEK_CUR) base = m->pos;
    if (whence == SEEK_END) base = m->bytes.size();
    // libtiff passes negative offsets as wrapped unsigned values: add modulo 2^64.
    const uint64_t target = base + off;
    if (whence != SEEK_SET && int64_t(off) < 0 && target > base) return toff_t(-1);
    m->pos = target;
    return target;
}
int memory_close(thandle_t) { return 0; }
toff_t memory_size(thandle_t h) { return static_cast<MemoryFile*>(h)->bytes.size(); }
int memory_map(thandle_t, void**, toff_t*) { return 0; }
void memory_unmap(thandle_t, void*, toff_t) {}

[[noreturn]] void tag_error(const std::string& source, const std::string& tag, const std::string& what) {
    throw file_error(source, "TIFF " + tag + " " + what);
}

void check_libtiff(int ok, const Messages& m, const std::string& source, const std::string& what) {
    if (!ok) throw file_error(source, what + (m.error.empty() ? "" : " (" + m.error + ")"));
}

// The type of the current page, from its tags.
VoxelType page_type(TIFF* tif, const std::string& source) {
    uint16_t samples = 1, bits = 1, format = SAMPLEFORMAT_UINT, photometric = PHOTOMETRIC_MINISBLACK;
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &samples);
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
    TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric);
    if (samples != 1) {
        tag_error(source, "SamplesPerPixel", "is " + std::to_string(samples) +
                                                 "; voltex reads grayscale (1 sample) slices only");
    }
    // The lossless codecs CT exports use. Others (old-style JPEG, ThunderScan, ...) are rare in
    // grayscale slices and the least exercised code in libtiff: not worth their risk.
    uint16_t compression = COMPRESSION_NONE;
    TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &compression);
    if (compression != COMPRESSION_NONE && compression != COMPRESSION_LZW && compression != COMPRESSION_ADOBE_DEFLATE &&
        compression != COMPRESSION_DEFLATE && compression != COMPRESSION_PACKBITS) {
        tag_error(source, "Compression", "is " + std::to_string(compression) +
                                             "; voltex reads uncompressed, LZW, Deflate and PackBits slices");
    }
    if (photometric != PHOTOMETRIC_MINISBLACK) {
        tag_error(source, "PhotometricInterpretation",
                  "is " + std::to_string(photometric) + "; voltex reads min-is-black (1) slices only");
    }
    if (bits == 8 && format == SAMPLEFORMAT_UINT) return VoxelType::U8;
    if (bits == 8 && format == SAMPLEFORMAT_INT) return VoxelType::I8;
    if (bits == 16 && format == SAMPLEFORMAT_UINT) return VoxelType::U16;
    if (bits == 16 && format == SAMPLEFORMAT_INT) return VoxelType::I16;
    if (bits == 32 && format == SAMPLEFORMAT_IEEEFP) return VoxelType::F32;
    tag_error(source, "BitsPerSample/SampleFormat",
              "are " + std::to_string(bits) + "/" + std::to_string(format) +
                  "; voltex reads 8- or 16-bit integers (SampleFormat 1 or 2) and 32-bit floats (3)");
}

// Decodes the current page into `out` (width * height samples of the page's type, host byte
// order as libtiff gives them, x fastest, top row first).
void read_page(TIFF* tif, const Messages& m, const std::string& source, uint32_t width,
               uint32_t height, uint64_t file_bytes, uint8_t* out) {
    uint16_t bits = 8, format = SAMPLEFORMAT_UINT;
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
    const std::size_t sample = bits / 8;
    if (TIFFIsTiled(tif)) {
        uint32_t tw = 0, th = 0;
        if (!TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw) || !TIFFGetField(tif, TIFFTAG_TILELENGTH, &th) ||
            tw == 0 || th == 0) {
            tag_error(source, "TileWidth/TileLength", "are missing or 0");
        }
        const uint64_t tile_bytes = uint64_t(tw) * th * sample;
        check_decoded_size(tile_bytes, file_bytes, source);
        if (uint64_t(TIFFTileSize64(tif)) != tile_bytes) {
            check_libtiff(0, m, source, "TIFF tile size does not match TileWidth x TileLength");
        }
        std::vector<uint8_t> tile(tile_bytes);
        for (uint32_t ty = 0; ty < height; ty += th) {
            for (uint32_t tx = 0; tx < width; tx += tw) {
                check_libtiff(TIFFReadTile(tif, tile.data(), tx, ty, 0, 0) >= 0, m, source,
                              "cannot decode the tile at " + std::to_string(tx) + "," + std::to_string(ty));
                const uint32_t w = std::min(tw, width - tx), h = std::min(th, height - ty);
                for (uint32_t y = 0; y < h; ++y) {
                    std::memcpy(out + (std::size_t(ty + y) * width + tx) * sample,
                                tile.data() + std::size_t(y) * tw * sample, std::size_t(w) * sample);
                }
            }
        }
        return;
    }
    if (uint64_t(TIFFScanlineSize64(tif)) != uint64_t(width) * sample) {
        check_libtiff(0, m, source, "TIFF row size does not match ImageWidth x BitsPerSample");
    }
    std::vector<uint8_t> row(std::size_t(width) * sample);
    for (uint32_t y = 0; y < height; ++y) {
        check_libtiff(TIFFReadScanline(tif, row.data(), y, 0) >= 0, m, source,
                      "cannot decode row " + std::to_string(y));
        std::memcpy(out + std::size_t(y) * width * sample, row.data(), std::size_t(width) * sample);
    }
}

// Appends every page of an open TIFF to `v` (the first page sets dims[0..1] and type).
void append_pages(TIFF* tif, Messages& m, const std::string& source, uint64_t file_bytes, Volume& v,
                  const std::string& first_file) {
    uint64_t decoded = 0;  // bytes of all pages of this file so far
    for (;;) {
        uint32_t width = 0, height = 0;
        if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &width)) tag_error(source, "ImageWidth", "is missing");
        if (!TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &height)) tag_error(source, "ImageLength", "is missing");
        const VoxelType type = page_type(tif, source);
        const bool first_page = v.empty();
        if (first_page) {
            v.dims = {width, height, 0};
            allocate_samples(v, type);
        } else if (width != v.dims[0] || height != v.dims[1] || type != v.type()) {
            throw file_error(source, "page " + std::to_string(TIFFCurrentDirectory(tif)) + " is " +
                                         std::to_string(width) + "x" + std::to_string(height) + " " +
                                         voxel_type_name(type) + ", but the slices of " + first_file +
                                         " are " + dims_text(std::array<uint32_t, 3>{v.dims[0], v.dims[1], 1}) +
                                         " " + voxel_type_name(v.type()) + "; every slice must agree");
        }
        check_dims({width, height, int64_t(v.dims[2]) + 1}, source);
        uint16_t bits = 8;
        TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
        decoded += uint64_t(width) * height * (bits / 8);
        check_decoded_size(decoded, file_bytes, source);
        uint8_t* page = std::visit(
            [&](auto& samples) {
                const std::size_t before = samples.size();
                samples.resize(before + std::size_t(width) * height);
                return reinterpret_cast<uint8_t*>(samples.data() + before);
            },
            v.samples);
        read_page(tif, m, source, width, height, file_bytes, page);
        ++v.dims[2];

        m.error.clear();
        if (!TIFFReadDirectory(tif)) {
            if (!m.error.empty()) throw file_error(source, "cannot read the next page (" + m.error + ")");
            return;
        }
    }
}

Volume finish(Volume v, const std::string& source) {
    if (v.empty()) throw file_error(source, "no TIFF pages");
    v.source = source;
    check_finite_values(v);
    return v;
}

bool has_tiff_name(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".tif" || ext == ".tiff";
}

std::vector<std::string> tiff_files(const std::string& folder) {
    std::vector<std::string> files;
    for (const std::string& path : regular_files(folder)) {
        const BytesPrefix head = read_file_prefix(path, 4, Gunzip::Never);
        if (has_tiff_magic(head.bytes)) {
            files.push_back(path);
        } else if (has_tiff_name(path)) {
            // Skipping it would leave a hole in the stack that nobody notices.
            throw file_error(path, "is named like a TIFF slice but is not a TIFF file");
        }
    }
    std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
        return natural_less(fs::path(a).filename().string(), fs::path(b).filename().string());
    });
    return files;
}

void read_file_into(const std::string& path, Volume& v, const std::string& first_file) {
    Messages m;
    auto options = open_options(m);
    // "m": no memory mapping, so a file truncated while mapped cannot raise SIGBUS.
    TiffPtr tif(TIFFOpenExt(path.c_str(), "rm", options.get()));
    check_libtiff(tif != nullptr, m, path, "cannot open as TIFF");
    std::error_code ec;
    const uint64_t size = fs::file_size(path, ec);
    append_pages(tif.get(), m, path, ec ? 0 : size, v, first_file);
}

}  // namespace

bool has_tiff_magic(std::span<const uint8_t> b) {
    if (b.size() < 4) return false;
    const bool little = b[0] == 'I' && b[1] == 'I' && (b[2] == 42 || b[2] == 43) && b[3] == 0;
    const bool big = b[0] == 'M' && b[1] == 'M' && b[2] == 0 && (b[3] == 42 || b[3] == 43);
    return little || big;
}

bool natural_less(const std::string& a, const std::string& b) {
    auto digit = [](char c) { return c >= '0' && c <= '9'; };
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (digit(a[i]) && digit(b[j])) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && digit(a[ie])) ++ie;
            while (je < b.size() && digit(b[je])) ++je;
            // Compare numerically without parsing (runs may be longer than any integer type):
            // skip leading zeros, then the longer run is larger, then digit by digit.
            std::size_t is = i, js = j;
            while (is + 1 < ie && a[is] == '0') ++is;
            while (js + 1 < je && b[js] == '0') ++js;
            if (ie - is != je - js) return ie - is < je - js;
            const int c = a.compare(is, ie - is, b, js, je - js);
            if (c != 0) return c < 0;
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
            ++i;
            ++j;
        }
    }
    if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
    return a < b;  // equal under the natural order ("01" and "1"): any fixed order will do
}

Volume read_tiff_pages(std::span<const uint8_t> bytes, const std::string& source) {
    Messages m;
    auto options = open_options(m);
    MemoryFile file{bytes, 0};
    TiffPtr tif(TIFFClientOpenExt(source.c_str(), "rm", &file, memory_read, memory_write, memory_seek,
                                  memory_close, memory_size, memory_map, memory_unmap, options.get()));
    check_libtiff(tif != nullptr, m, source, "cannot open as TIFF");
    Volume v;
    append_pages(tif.get(), m, source, bytes.size(), v, source);
    return finish(std::move(v), source);
}

Volume read_tiff_stack(const std::string& path, const std::array<double, 3>& spacing) {
    for (double s : spacing) {
        if (!std::isfinite(s) || s <= 0) throw file_error(path, "TIFF stack spacing must be positive");
    }
    std::error_code ec;
    Volume v;
    if (fs::is_directory(path, ec)) {
        const std::vector<std::string> files = tiff_files(path);
        if (files.empty()) throw file_error(path, "no TIFF files in this folder");
        // Slices of one size on disk (the usual uncompressed stack) let the volume be sized
        // once from the first; otherwise it grows as slices arrive, so that one real slice and
        // many tiny impostors cannot make it reserve gigabytes.
        std::error_code size_ec;
        const uintmax_t first_size = fs::file_size(files.front(), size_ec);
        const bool same_size = !size_ec && std::all_of(files.begin(), files.end(), [&](const std::string& f) {
            std::error_code e;
            return fs::file_size(f, e) == first_size && !e;
        });
        for (const std::string& f : files) {
            read_file_into(f, v, fs::path(files.front()).filename().string());
            if (f == files.front() && same_size) {
                check_dims({v.dims[0], v.dims[1], int64_t(files.size()) * v.dims[2]}, path);
                std::visit([&](auto& samples) { samples.reserve(std::size_t(v.dims[0]) * v.dims[1] * v.dims[2] * files.size()); },
                           v.samples);
            }
        }
    } else {
        read_file_into(path, v, fs::path(path).filename().string());
    }
    v.spacing = spacing;
    return finish(std::move(v), path);
}

}  // namespace voltex
