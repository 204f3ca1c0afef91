#include "util/png_io.h"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <new>
#include <span>

#include "util/atomic_file.h"
#include "util/error.h"

// libpng reports errors by longjmp() to the setjmp() in our code. A longjmp that skips a C++
// object with a destructor is undefined behaviour, so every function below that calls setjmp
// keeps only plain locals; anything with a destructor (buffers, the FILE, libpng's structs)
// lives in a context object owned by the caller, which cleans up normally afterwards.

namespace voltex {
namespace {

// Plain char arrays, not std::string: they are written just before a longjmp.
struct PngMessage {
    char error[256] = "unknown libpng error";
    char warning[256] = "";  // the last one; often the detail behind a terse error
};

[[noreturn]] void on_png_error(png_structp png, png_const_charp message) {
    auto* out = static_cast<PngMessage*>(png_get_error_ptr(png));
    std::snprintf(out->error, sizeof(out->error), "%s", message ? message : "libpng error");
    png_longjmp(png, 1);
}

// Kept rather than printed: libpng would write them to stderr, and most (an unknown chunk,
// say) do not affect the pixels.
void on_png_warning(png_structp png, png_const_charp message) {
    auto* out = static_cast<PngMessage*>(png_get_error_ptr(png));
    std::snprintf(out->warning, sizeof(out->warning), "%s", message ? message : "");
}

// "Invalid IHDR data (Image width is zero in IHDR)"
std::string describe(const PngMessage& m) {
    std::string s = m.error;
    if (m.warning[0] != '\0') s += std::string(" (") + m.warning + ")";
    return s;
}

// ---- writing -----------------------------------------------------------------------------

struct WriteContext {
    PngMessage message;
    png_structp png = nullptr;
    png_infop info = nullptr;
    std::vector<uint8_t> bytes;  // the encoded file
    std::vector<png_bytep> rows;
    ~WriteContext() { png_destroy_write_struct(&png, &info); }
};

void append_bytes(png_structp png, png_bytep data, png_size_t size) {
    auto* ctx = static_cast<WriteContext*>(png_get_io_ptr(png));
    bool ok = true;
    try {
        ctx->bytes.insert(ctx->bytes.end(), data, data + size);
    } catch (const std::bad_alloc&) {
        ok = false;  // png_error must not longjmp out of the catch block
    }
    if (!ok) png_error(png, "out of memory");
}

void flush_nothing(png_structp) {}

// Returns false with ctx.message set if libpng failed.
bool encode_png(WriteContext& ctx, uint32_t width, uint32_t height, const uint8_t* rgba) {
    if (setjmp(png_jmpbuf(ctx.png))) return false;
    png_set_write_fn(ctx.png, &ctx, append_bytes, flush_nothing);
    png_set_IHDR(ctx.png, ctx.info, width, height, 8, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    ctx.rows.resize(height);
    for (uint32_t y = 0; y < height; ++y) {
        // libpng's row type is non-const for historic reasons; it does not write through it.
        ctx.rows[y] = const_cast<png_bytep>(rgba + std::size_t(y) * width * 4);
    }
    png_set_rows(ctx.png, ctx.info, ctx.rows.data());
    png_write_png(ctx.png, ctx.info, PNG_TRANSFORM_IDENTITY, nullptr);
    return true;
}

// ---- reading -----------------------------------------------------------------------------

// Guards the pixel allocation against a corrupt header claiming a huge image: 2^28 pixels is
// 1 GiB of RGBA, far beyond any chart or test render.
constexpr uint64_t kMaxPixels = uint64_t(1) << 28;

struct ReadContext {
    PngMessage message;
    std::FILE* file = nullptr;
    png_structp png = nullptr;
    png_infop info = nullptr;
    std::vector<png_bytep> rows;
    ~ReadContext() {
        png_destroy_read_struct(&png, &info, nullptr);
        if (file) std::fclose(file);
    }
};

// libpng's own reader reports a short file as "Read Error"; say what it usually means.
void read_from_file(png_structp png, png_bytep data, png_size_t size) {
    auto* file = static_cast<std::FILE*>(png_get_io_ptr(png));
    if (std::fread(data, 1, size, file) != size) {
        png_error(png, std::ferror(file) ? "read error" : "file ends early (truncated?)");
    }
}

// Returns false with ctx.message set if libpng failed. `out` is filled in on success.
bool decode_png(ReadContext& ctx, Rgba8Image& out) {
    if (setjmp(png_jmpbuf(ctx.png))) return false;
    png_set_read_fn(ctx.png, ctx.file, read_from_file);
    png_set_sig_bytes(ctx.png, 8);  // the caller already read and checked the signature
    png_read_info(ctx.png, ctx.info);

    // Normalise every PNG flavour to 8-bit RGBA.
    png_set_expand(ctx.png);    // palette -> RGB, grey < 8 bits -> 8, tRNS -> alpha
    png_set_scale_16(ctx.png);  // 16-bit -> 8-bit, rounded
    png_set_gray_to_rgb(ctx.png);
    png_set_add_alpha(ctx.png, 0xff, PNG_FILLER_AFTER);  // only affects images without alpha
    png_set_interlace_handling(ctx.png);
    png_read_update_info(ctx.png, ctx.info);

    uint32_t width = png_get_image_width(ctx.png, ctx.info);
    uint32_t height = png_get_image_height(ctx.png, ctx.info);
    if (uint64_t(width) * height > kMaxPixels) png_error(ctx.png, "image too large");
    if (png_get_rowbytes(ctx.png, ctx.info) != std::size_t(width) * 4) {
        png_error(ctx.png, "unexpected row size after conversion to RGBA");
    }
    out.width = width;
    out.height = height;
    out.rgba.assign(std::size_t(width) * height * 4, 0);
    ctx.rows.resize(height);
    for (uint32_t y = 0; y < height; ++y) {
        ctx.rows[y] = out.rgba.data() + std::size_t(y) * width * 4;
    }
    png_read_image(ctx.png, ctx.rows.data());
    png_read_end(ctx.png, nullptr);
    return true;
}

}  // namespace

void write_png_rgba8(const std::string& path, uint32_t width, uint32_t height,
                     const uint8_t* rgba) {
    if (!rgba && width != 0 && height != 0) throw file_error(path, "no pixel data to write");
    WriteContext ctx;
    ctx.png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx.message, on_png_error, on_png_warning);
    if (ctx.png) ctx.info = png_create_info_struct(ctx.png);
    if (!ctx.info) throw file_error(path, "out of memory");
    if (!encode_png(ctx, width, height, rgba)) {
        throw file_error(path, "cannot encode PNG: " + describe(ctx.message));
    }
    write_file_atomically(path, std::span<const uint8_t>(ctx.bytes));
}

void write_png_rgba8(const std::string& path, const Rgba8Image& image) {
    if (image.rgba.size() != std::size_t(image.width) * image.height * 4) {
        throw file_error(path, "image buffer size does not match its width and height");
    }
    write_png_rgba8(path, image.width, image.height, image.rgba.data());
}

Rgba8Image read_png_rgba8(const std::string& path) {
    ReadContext ctx;
    ctx.file = std::fopen(path.c_str(), "rb");
    if (!ctx.file) throw file_error(path, std::string("cannot open: ") + std::strerror(errno));
    png_byte signature[8] = {};
    if (std::fread(signature, 1, 8, ctx.file) != 8 || png_sig_cmp(signature, 0, 8) != 0) {
        throw file_error(path, "not a PNG file");
    }
    ctx.png =
        png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx.message, on_png_error, on_png_warning);
    if (ctx.png) ctx.info = png_create_info_struct(ctx.png);
    if (!ctx.info) throw file_error(path, "out of memory");
    Rgba8Image image;
    if (!decode_png(ctx, image)) {
        throw file_error(path, "corrupt PNG: " + describe(ctx.message));
    }
    return image;
}

}  // namespace voltex
