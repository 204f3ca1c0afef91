// The element walk of dicom_structure.h: tags and lengths only, values are skipped.
#include "volume/dicom_structure.h"

#include <cstdio>
#include <cstring>

#include "util/error.h"

namespace voltex {
namespace {

constexpr std::size_t kPreamble = 128;
constexpr uint32_t kUndefined = 0xFFFFFFFF;
// Real files nest a few levels (a sequence in a sequence in an item); more is an attack on
// the recursion, GDCM's and ours.
constexpr int kMaxDepth = 16;

constexpr uint16_t kItemGroup = 0xFFFE;
constexpr uint16_t kItem = 0xE000;
constexpr uint16_t kItemEnd = 0xE00D;
constexpr uint16_t kSequenceEnd = 0xE0DD;

struct Syntax {
    bool implicit_vr;
    bool big_endian;
};

struct KnownSyntax {
    const char* uid;
    Syntax syntax;
    bool encapsulated;
};

// The transfer syntaxes GDCM decodes from Debian's build: native ones and the JPEG, JPEG-LS,
// JPEG 2000 and RLE families, all explicit VR little endian.
constexpr KnownSyntax kSyntaxes[] = {
    {"1.2.840.10008.1.2", {true, false}, false},
    {"1.2.840.10008.1.2.1", {false, false}, false},
    {"1.2.840.10008.1.2.2", {false, true}, false},
    {"1.2.840.10008.1.2.4.50", {false, false}, true},
    {"1.2.840.10008.1.2.4.51", {false, false}, true},
    {"1.2.840.10008.1.2.4.57", {false, false}, true},
    {"1.2.840.10008.1.2.4.70", {false, false}, true},
    {"1.2.840.10008.1.2.4.80", {false, false}, true},
    {"1.2.840.10008.1.2.4.81", {false, false}, true},
    {"1.2.840.10008.1.2.4.90", {false, false}, true},
    {"1.2.840.10008.1.2.4.91", {false, false}, true},
    {"1.2.840.10008.1.2.5", {false, false}, true},
};

std::string tag_text(uint16_t group, uint16_t element) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "(%04X,%04X)", group, element);
    return buf;
}

// VRs whose explicit encoding has 2 reserved bytes and a 32-bit length (PS3.5 7.1.2).
bool has_long_length(const char vr[2]) {
    static const char* kLong[] = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ",
                                  "SV", "UC", "UN", "UR", "UT", "UV"};
    for (const char* v : kLong) {
        if (vr[0] == v[0] && vr[1] == v[1]) return true;
    }
    return false;
}

// Every VR of PS3.5 6.2. GDCM reads a VR it does not know with a 32-bit length, the
// standard's rule for future VRs; the walk refuses such an element instead, so that the two
// never disagree about where an element ends.
bool is_known_vr(const char vr[2]) {
    static const char* kKnown[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD", "IS", "LO",
                                   "LT", "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ",
                                   "SS", "ST", "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT",
                                   "UV"};
    for (const char* v : kKnown) {
        if (vr[0] == v[0] && vr[1] == v[1]) return true;
    }
    return false;
}

struct Header {
    uint16_t group = 0, element = 0;
    char vr[2] = {0, 0};  // zero for implicit VR and for item tags
    uint32_t length = 0;
    std::size_t size = 0;  // bytes of the tag, VR and length fields

    bool is(const char* v) const { return vr[0] == v[0] && vr[1] == v[1]; }
};

class Walker {
public:
    Walker(std::span<const uint8_t> bytes, const std::string& source)
        : bytes_(bytes), source_(source) {}

    DicomStructure run() {
        if (!has_dicom_magic(bytes_)) {
            throw file_error(source_, "not a DICOM file (no 'DICM' at byte 128; files without "
                                      "the Part 10 preamble are not supported)");
        }
        std::size_t pos = kPreamble + 4;
        read_meta(pos);
        Syntax syntax{};
        bool known = false;
        for (const KnownSyntax& k : kSyntaxes) {
            if (out_.transfer_syntax == k.uid) {
                syntax = k.syntax;
                out_.encapsulated = k.encapsulated;
                known = true;
            }
        }
        if (!known) {
            const std::string what = out_.transfer_syntax == "1.2.840.10008.1.2.1.99"
                                         ? " (deflated)"
                                         : "";
            throw file_error(source_, "DICOM TransferSyntaxUID (0002,0010) '" +
                                          out_.transfer_syntax + "'" + what +
                                          " is not supported (native, JPEG, JPEG-LS, "
                                          "JPEG 2000 and RLE are)");
        }
        dataset(pos, bytes_.size(), syntax, false, 0);
        return out_;
    }

private:
    std::span<const uint8_t> bytes_;
    const std::string& source_;
    DicomStructure out_;

    [[noreturn]] void fail(std::size_t at, const std::string& what) const {
        throw file_error(source_, "DICOM structure at byte " + std::to_string(at) + ": " + what);
    }

    uint16_t u16(std::size_t at, bool big) const {
        const uint8_t* p = bytes_.data() + at;
        return big ? static_cast<uint16_t>(p[0] << 8 | p[1])
                   : static_cast<uint16_t>(p[1] << 8 | p[0]);
    }
    uint32_t u32(std::size_t at, bool big) const {
        const uint8_t* p = bytes_.data() + at;
        return big ? uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]
                   : uint32_t(p[3]) << 24 | uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | p[0];
    }

    Header header(std::size_t pos, std::size_t end, Syntax s) const {
        if (end - pos < 8) fail(pos, "truncated element header");
        Header h;
        h.group = u16(pos, s.big_endian);
        h.element = u16(pos + 2, s.big_endian);
        if (h.group == kItemGroup || s.implicit_vr) {
            h.length = u32(pos + 4, s.big_endian);
            h.size = 8;
            return h;
        }
        h.vr[0] = static_cast<char>(bytes_[pos + 4]);
        h.vr[1] = static_cast<char>(bytes_[pos + 5]);
        if (!is_known_vr(h.vr)) {
            fail(pos, "element " + tag_text(h.group, h.element) + " has no valid VR");
        }
        if (has_long_length(h.vr)) {
            if (end - pos < 12) fail(pos, "truncated element header");
            h.length = u32(pos + 8, s.big_endian);
            h.size = 12;
        } else {
            h.length = u16(pos + 6, s.big_endian);
            h.size = 8;
        }
        return h;
    }

    void check_fits(const Header& h, std::size_t pos, std::size_t end) const {
        if (h.length > end - pos) {
            fail(pos, "element " + tag_text(h.group, h.element) + " claims " +
                          std::to_string(h.length) + " bytes, only " + std::to_string(end - pos) +
                          " remain in its " + (end == bytes_.size() ? "file" : "container"));
        }
    }

    // Group 0002: always explicit VR little endian, and holds the transfer syntax.
    void read_meta(std::size_t& pos) {
        const Syntax meta{false, false};
        while (bytes_.size() - pos >= 8 && u16(pos, false) == 0x0002) {
            const Header h = header(pos, bytes_.size(), meta);
            if (h.length == kUndefined) {
                fail(pos, "meta element " + tag_text(h.group, h.element) + " has no length");
            }
            pos += h.size;
            check_fits(h, pos, bytes_.size());
            if (h.element == 0x0010) {
                std::string uid(reinterpret_cast<const char*>(bytes_.data() + pos), h.length);
                while (!uid.empty() && (uid.back() == '\0' || uid.back() == ' ')) uid.pop_back();
                out_.transfer_syntax = uid;
            }
            pos += h.length;
        }
        if (out_.transfer_syntax.empty()) {
            throw file_error(source_, "DICOM TransferSyntaxUID (0002,0010) is missing");
        }
    }

    // Elements in [pos, end); with `in_item`, an item delimiter ends them early.
    void dataset(std::size_t& pos, std::size_t end, Syntax s, bool in_item, int depth) {
        if (depth > kMaxDepth) fail(pos, "sequences nested deeper than 16 levels");
        uint32_t previous_tag = 0;
        bool first = true;
        while (pos < end) {
            const std::size_t start = pos;
            const Header h = header(pos, end, s);
            if (h.group == kItemGroup) {
                if (in_item && h.element == kItemEnd) {
                    delimiter_length(h.length, start);
                    pos += h.size;
                    return;
                }
                fail(start, "unexpected " + tag_text(h.group, h.element) + " outside a sequence");
            }
            // PS3.5 7.1: ascending tags, each at most once, and no meta group after the meta.
            // GDCM copes with disorder in ways of its own (found by fuzz_dicom: a file made of
            // several files' pieces made it allocate 739 MiB), so disorder is refused.
            const uint32_t tag = uint32_t(h.group) << 16 | h.element;
            if ((!first && tag <= previous_tag) || h.group == 0x0002) {
                fail(start, "element " + tag_text(h.group, h.element) +
                                (h.group == 0x0002 ? " of the meta group inside the data set"
                                                   : " out of order (tags must ascend)"));
            }
            first = false;
            previous_tag = tag;
            pos += h.size;
            const bool pixel_data = depth == 0 && h.group == 0x7FE0 && h.element == 0x0010;
            if (h.length == kUndefined) {
                if (pixel_data && !s.implicit_vr) {
                    if (!h.is("OB") && !h.is("OW") && !h.is("UN")) {
                        fail(start, "encapsulated pixel data (7FE0,0010) with VR " + std::string(h.vr, 2) +
                                        " (must be OB)");
                    }
                    out_.has_pixel_data = true;
                    fragments(pos, end);
                } else if (s.implicit_vr || h.is("SQ")) {
                    sequence(pos, end, true, s, depth + 1);
                } else if (h.is("UN")) {
                    // An undefined-length UN holds an implicit little-endian sequence (CP-246).
                    sequence(pos, end, true, Syntax{true, false}, depth + 1);
                } else {
                    fail(start, "element " + tag_text(h.group, h.element) + " (VR " +
                                    std::string(h.vr, 2) + ") has undefined length");
                }
                continue;
            }
            check_fits(h, pos, end);
            const std::size_t value_end = pos + h.length;
            if (h.is("SQ")) {
                std::size_t p = pos;
                sequence(p, value_end, false, s, depth + 1);
            } else if ((s.implicit_vr || h.is("UN")) && starts_item(pos, value_end, s)) {
                // Without a dictionary an implicit element that starts with an item tag is a
                // sequence; GDCM parses it as one, so its items must hold up too.
                std::size_t p = pos;
                sequence(p, value_end, false, h.is("UN") ? Syntax{true, false} : s, depth + 1);
            }
            if (pixel_data) {
                out_.has_pixel_data = true;
                out_.pixel_data_bytes = h.length;
            }
            pos = value_end;
        }
        if (in_item) fail(pos, "item without its end marker (FFFE,E00D)");
    }

    // Delimiters carry length 0 (PS3.5 7.5); GDCM would allocate whatever they claim.
    void delimiter_length(uint32_t length, std::size_t at) const {
        if (length != 0) fail(at, "delimiter with length " + std::to_string(length) + " (must be 0)");
    }

    bool starts_item(std::size_t pos, std::size_t end, Syntax s) const {
        return end - pos >= 8 && u16(pos, s.big_endian) == kItemGroup &&
               u16(pos + 2, s.big_endian) == kItem;
    }

    // Items of a sequence: up to `end` (defined length) or up to (FFFE,E0DD).
    void sequence(std::size_t& pos, std::size_t end, bool undefined, Syntax s, int depth) {
        if (depth > kMaxDepth) fail(pos, "sequences nested deeper than 16 levels");
        while (pos < end) {
            const std::size_t start = pos;
            if (end - pos < 8) fail(pos, "truncated item header");
            const uint16_t group = u16(pos, s.big_endian);
            const uint16_t element = u16(pos + 2, s.big_endian);
            const uint32_t length = u32(pos + 4, s.big_endian);
            pos += 8;
            if (group == kItemGroup && element == kSequenceEnd && undefined) {
                delimiter_length(length, start);
                return;
            }
            if (group != kItemGroup || element != kItem) {
                fail(start, "expected an item (FFFE,E000) in a sequence, found " +
                                tag_text(group, element));
            }
            if (length == kUndefined) {
                dataset(pos, end, s, true, depth + 1);
            } else {
                if (length > end - pos) {
                    fail(start, "item claims " + std::to_string(length) + " bytes, only " +
                                    std::to_string(end - pos) + " remain");
                }
                std::size_t p = pos;
                dataset(p, pos + length, s, false, depth + 1);
                pos += length;
            }
        }
        if (undefined) fail(pos, "sequence without its end marker (FFFE,E0DD)");
    }

    // Encapsulated pixel data: items of raw bytes (offset table, then fragments) up to
    // (FFFE,E0DD); always little endian.
    void fragments(std::size_t& pos, std::size_t end) {
        bool first_item = true;
        for (;;) {
            const std::size_t start = pos;
            if (end - pos < 8) fail(pos, "encapsulated pixel data without its end marker");
            const uint16_t group = u16(pos, false);
            const uint16_t element = u16(pos + 2, false);
            const uint32_t length = u32(pos + 4, false);
            pos += 8;
            if (group == kItemGroup && element == kSequenceEnd) {
                delimiter_length(length, start);
                return;
            }
            if (group != kItemGroup || element != kItem || length == kUndefined) {
                fail(start, "expected a pixel data fragment (FFFE,E000) of defined length");
            }
            if (length > end - pos) {
                fail(start, "pixel data fragment claims " + std::to_string(length) +
                                " bytes, only " + std::to_string(end - pos) + " remain");
            }
            if (!first_item) out_.fragments.push_back({pos, length});
            first_item = false;  // the first item is the basic offset table
            out_.pixel_data_bytes += length;
            pos += length;
        }
    }
};

}  // namespace

bool has_dicom_magic(std::span<const uint8_t> bytes) {
    return bytes.size() >= kPreamble + 4 && std::memcmp(bytes.data() + kPreamble, "DICM", 4) == 0;
}

DicomStructure check_dicom_structure(std::span<const uint8_t> bytes, const std::string& source) {
    return Walker(bytes, source).run();
}

}  // namespace voltex
