// Frame headers of JPEG (ITU T.81), JPEG-LS (T.87), JPEG 2000 (T.800) and DICOM RLE (PS3.5
// annex G): just enough parsing to read the image size, every read bounds-checked.
#include "volume/dicom_codestream.h"

#include <algorithm>
#include <optional>

#include "util/error.h"

namespace voltex {
namespace {

struct Image {
    uint32_t width = 0, height = 0, components = 0, precision = 0;
};

struct Reader {
    std::span<const uint8_t> b;
    bool has(std::size_t at, std::size_t n) const { return at <= b.size() && n <= b.size() - at; }
    uint32_t u16(std::size_t at) const { return uint32_t(b[at]) << 8 | b[at + 1]; }
    uint32_t u32(std::size_t at) const { return u16(at) << 16 | u16(at + 2); }
    uint32_t u32le(std::size_t at) const {
        return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
    }
};

bool is_frame_marker(uint8_t m) {
    // SOF0..SOF15 without DHT (C4), JPG (C8) and DAC (CC); F7 is JPEG-LS's SOF55.
    return (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) || m == 0xF7;
}

// Marker segments that may come between SOI and the first SOS: tables, restart interval,
// application data, comments, JPEG-LS parameters.
bool is_table_marker(uint8_t m) {
    return m == 0xC4 || m == 0xCC || m == 0xDB || m == 0xDD || (m >= 0xE0 && m <= 0xEF) ||
           m == 0xFE || m == 0xF8;
}

// JPEG and JPEG-LS: SOI, marker segments, one frame header, more segments, SOS. The walk is
// strict because GDCM asserts (and Debian builds it with assertions on) when the IJG library
// warns while reading the header: bytes between markers, a stream that ends before its scan,
// odd JFIF or Adobe segments.
std::optional<Image> jpeg_frame(const Reader& r, std::size_t& scan) {
    if (!r.has(0, 2) || r.b[0] != 0xFF || r.b[1] != 0xD8) return std::nullopt;
    std::size_t pos = 2;
    std::optional<Image> frame;
    while (r.has(pos, 4)) {
        if (r.b[pos] != 0xFF) return std::nullopt;  // extraneous bytes before a marker
        const uint8_t marker = r.b[pos + 1];
        if (marker == 0xFF) {  // fill byte
            ++pos;
            continue;
        }
        const uint32_t length = r.u16(pos + 2);
        if (length < 2 || !r.has(pos + 2, length)) return std::nullopt;
        const std::size_t body = pos + 4;
        if (marker == 0xDA) {  // the scan starts
            scan = pos + 2 + length;
            return length >= 3 ? frame : std::nullopt;
        }
        if (is_frame_marker(marker)) {
            if (frame || length < 8) return std::nullopt;  // one frame per image
            Image im;
            im.precision = r.b[body];
            im.height = r.u16(body + 1);
            im.width = r.u16(body + 3);
            im.components = r.b[body + 5];
            frame = im;
        } else if (!is_table_marker(marker)) {
            return std::nullopt;
        } else if (marker == 0xE0 && length >= 7 && r.u32(body) == 0x4A464946) {  // "JFIF"
            if (r.b[body + 5] != 1) return std::nullopt;  // IJG warns on another major version
        } else if (marker == 0xEE && length >= 12 && r.u32(body) == 0x41646F62) {  // "Adob"
            if (r.b[body + 11] > 2) return std::nullopt;  // unknown colour transform: IJG warns
        }
        pos += 2 + length;
    }
    return std::nullopt;  // ends before its scan
}

// JPEG 2000: a raw codestream (PS3.5 A.4.4; a JP2 file wrapper is refused: GDCM walks its boxes
// without bounds checks). SOC, SIZ, then marker segments up to the first SOD, each inside the
// pixel data: GDCM walks them itself before OpenJPEG sees the data, trusting every length and
// reading COD's fields unchecked (found by fuzz_dicom: an out-of-bounds read).
std::optional<Image> j2k_frame(const Reader& r) {
    if (!r.has(0, 4 + 38) || r.u16(0) != 0xFF4F || r.u16(2) != 0xFF51) return std::nullopt;
    const std::size_t p = 4;  // Lsiz
    const uint32_t lsiz = r.u16(p);
    const uint32_t x = r.u32(p + 4), y = r.u32(p + 8), x0 = r.u32(p + 12), y0 = r.u32(p + 16);
    if (x0 > x || y0 > y) return std::nullopt;
    Image im;
    im.width = x - x0;
    im.height = y - y0;
    im.components = r.u16(p + 36);
    if (im.components == 0 || lsiz != 38 + 3 * im.components || !r.has(p, lsiz)) return std::nullopt;
    for (uint32_t c = 0; c < im.components; ++c) {
        im.precision = std::max(im.precision, uint32_t(r.b[p + 38 + 3 * c] & 0x7F) + 1);
    }
    std::size_t pos = p + lsiz;
    while (r.has(pos, 2)) {
        const uint32_t marker = r.u16(pos);
        pos += 2;
        if ((marker & 0xFF00) != 0xFF00) return std::nullopt;
        if (marker == 0xFF93) return im;                             // SOD: tile data follows
        if (marker == 0xFF4F || marker == 0xFFD9) return std::nullopt;  // SOC again, EOC
        if (marker == 0xFF92 || (marker >= 0xFF30 && marker <= 0xFF3F)) continue;  // no length
        if (!r.has(pos, 2)) return std::nullopt;
        const uint32_t length = r.u16(pos);
        if (length < 2 || !r.has(pos, length)) return std::nullopt;
        if (marker == 0xFF52 && length < 12) return std::nullopt;  // COD: GDCM reads 10 bytes in
        pos += length;
    }
    return std::nullopt;  // no tile data
}

// From the first scan to the end: entropy-coded bytes, restart markers, further marker
// segments (more scans, tables), and EOI as the last marker with at most one padding byte after
// it. The IJG library inside GDCM loops for ever on a stream that ends without EOI (found by
// fuzz_dicom: a 1 KiB file hung the reader), and a segment length that jumps past the end has
// the same effect. JPEG-LS stuffs differently: after FF a byte below 0x80 is data.
bool jpeg_tail(const Reader& r, std::size_t pos, bool jpeg_ls) {
    while (pos < r.b.size()) {
        if (r.b[pos] != 0xFF) {
            ++pos;
            continue;
        }
        if (!r.has(pos, 2)) return false;
        const uint8_t m = r.b[pos + 1];
        if (jpeg_ls ? m < 0x80 : m == 0x00) {  // stuffed data
            pos += jpeg_ls ? 1 : 2;
        } else if (m == 0xFF) {
            ++pos;
        } else if (m >= 0xD0 && m <= 0xD7) {  // RSTn
            pos += 2;
        } else if (m == 0xD9) {
            return r.b.size() - (pos + 2) <= 1;
        } else if (m == 0xDA || m == 0xDC || is_table_marker(m)) {
            if (!r.has(pos + 2, 2)) return false;
            const uint32_t length = r.u16(pos + 2);
            if (length < 2 || !r.has(pos + 2, length)) return false;
            pos += 2 + length;
        } else {
            return false;
        }
    }
    return false;  // no EOI
}

}  // namespace

void check_codestream(std::span<const uint8_t> codestream, const std::string& ts, uint32_t columns,
                      uint32_t rows, int bits_allocated, const std::string& source) {
    const Reader r{codestream};
    const std::string what = "DICOM compressed pixel data (" + ts + "): ";
    if (ts == "1.2.840.10008.1.2.5") {
        // RLE: a 64-byte table, the segment count (one per byte of a sample) then offsets.
        if (!r.has(0, 64)) throw file_error(source, what + "RLE segment table is missing");
        const uint32_t segments = r.u32le(0);
        if (segments != uint32_t(bits_allocated / 8)) {
            throw file_error(source, what + "RLE holds " + std::to_string(segments) +
                                         " segments, BitsAllocated " + std::to_string(bits_allocated) +
                                         " needs " + std::to_string(bits_allocated / 8));
        }
        uint32_t previous = 64;
        for (uint32_t i = 0; i < segments; ++i) {
            const uint32_t offset = r.u32le(4 + 4 * std::size_t(i));
            if (offset < previous || offset >= codestream.size()) {
                throw file_error(source, what + "RLE segment " + std::to_string(i) + " lies outside the pixel data");
            }
            previous = offset;
        }
        return;
    }
    const bool j2k = ts == "1.2.840.10008.1.2.4.90" || ts == "1.2.840.10008.1.2.4.91";
    const bool jpeg_ls = ts == "1.2.840.10008.1.2.4.80" || ts == "1.2.840.10008.1.2.4.81";
    std::size_t scan = 0;
    std::optional<Image> im = j2k ? j2k_frame(r) : jpeg_frame(r, scan);
    if (im && !j2k && !jpeg_tail(r, scan, jpeg_ls)) {
        throw file_error(source, what + "the JPEG stream is corrupt after its header or does not end "
                                        "with EOI (truncated?)");
    }
    if (!im) {
        throw file_error(source, what + "the pixel data do not start with a well-formed " +
                                     (j2k ? "JPEG 2000 codestream" : "JPEG frame and scan header"));
    }
    if (im->width != columns || im->height != rows || im->components != 1 ||
        im->precision > uint32_t(bits_allocated) || im->precision == 0) {
        throw file_error(source, what + "the codestream holds " + std::to_string(im->width) + "x" +
                                     std::to_string(im->height) + " pixels of " + std::to_string(im->components) +
                                     " component(s) at " + std::to_string(im->precision) +
                                     " bits, the header says Columns x Rows " + std::to_string(columns) + "x" +
                                     std::to_string(rows) + " of one sample at BitsAllocated " +
                                     std::to_string(bits_allocated));
    }
}

}  // namespace voltex
