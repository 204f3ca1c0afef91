// One DICOM file: structure check, then GDCM for parsing and decoding, then our own checks of
// every field voltex uses.
#include "volume/dicom_slice.h"

#include <gdcmDataSet.h>
#include <gdcmDicts.h>
#include <gdcmGlobal.h>
#include <gdcmImage.h>
#include <gdcmReader.h>
#include <gdcmStringFilter.h>
#include <gdcmTag.h>
#include <gdcmTrace.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <istream>
#include <new>
#include <streambuf>

#include "util/error.h"
#include "volume/decode_limits.h"
#include "volume/dicom_codestream.h"
#include "volume/dicom_structure.h"
#include "volume/volume.h"

namespace voltex {
namespace {

// A read-only, seekable stream over bytes already in memory, so GDCM parses the very bytes
// that check_dicom_structure() walked (no second read of a file that may have changed).
class SpanBuffer : public std::streambuf {
public:
    explicit SpanBuffer(std::span<const uint8_t> bytes) {
        // streambuf wants char*; the get area is never written through.
        char* p = const_cast<char*>(reinterpret_cast<const char*>(bytes.data()));
        setg(p, p, p + bytes.size());
    }

protected:
    pos_type seekoff(off_type off, std::ios_base::seekdir dir,
                     std::ios_base::openmode which) override {
        if (!(which & std::ios_base::in)) return pos_type(off_type(-1));
        off_type base = 0;
        if (dir == std::ios_base::cur) base = gptr() - eback();
        if (dir == std::ios_base::end) base = egptr() - eback();
        const off_type target = base + off;
        if (target < 0 || target > egptr() - eback()) return pos_type(off_type(-1));
        setg(eback(), eback() + target, egptr());
        return pos_type(target);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }
};

// GDCM reports problems on std::cerr by default; voltex reports them as one-line errors.
void silence_gdcm() {
    static const bool once = [] {
        gdcm::Trace::SetDebug(false);
        gdcm::Trace::SetWarning(false);
        gdcm::Trace::SetError(false);
        return true;
    }();
    (void)once;
}

std::string tag_text(uint16_t group, uint16_t element) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "(%04X,%04X)", group, element);
    return buf;
}

std::string trim(const std::string& s) {
    std::size_t b = 0, e = s.size();
    while (b < e && (s[b] == ' ' || s[b] == '\0')) ++b;
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\0')) --e;
    return s.substr(b, e - b);
}

class Fields {
public:
    Fields(const gdcm::File& file, const std::string& source) : ds_(file.GetDataSet()), source_(source) {
        filter_.SetFile(file);
    }

    // The value as text ("" if the element is missing or empty).
    std::string text(uint16_t g, uint16_t e) const {
        const gdcm::Tag tag(g, e);
        if (!ds_.FindDataElement(tag) || ds_.GetDataElement(tag).IsEmpty()) return "";
        return trim(filter_.ToString(tag));
    }

    std::optional<int64_t> integer(const char* name, uint16_t g, uint16_t e) const {
        const std::string t = text(g, e);
        if (t.empty()) return std::nullopt;
        int64_t v = 0;
        const char* begin = t.data() + (t[0] == '+' ? 1 : 0);
        const auto [end, ec] = std::from_chars(begin, t.data() + t.size(), v);
        if (ec != std::errc() || end != t.data() + t.size()) fail(name, g, e, "'" + t + "' is not an integer");
        return v;
    }

    int64_t required_integer(const char* name, uint16_t g, uint16_t e) const {
        const auto v = integer(name, g, e);
        if (!v) fail(name, g, e, "is missing");
        return *v;
    }

    // A multi-valued decimal string ("a\b\c") with exactly `count` finite numbers.
    template <std::size_t N>
    std::optional<std::array<double, N>> decimals(const char* name, uint16_t g, uint16_t e) const {
        const std::string t = text(g, e);
        if (t.empty()) return std::nullopt;
        std::array<double, N> out{};
        std::size_t start = 0;
        for (std::size_t i = 0; i < N; ++i) {
            const std::size_t sep = t.find('\\', start);
            if ((i + 1 < N) != (sep != std::string::npos)) {
                fail(name, g, e, "'" + t + "' does not hold " + std::to_string(N) + " numbers");
            }
            std::string part = trim(t.substr(start, sep == std::string::npos ? std::string::npos : sep - start));
            if (!part.empty() && part[0] == '+') part.erase(0, 1);
            double v = 0;
            const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
            if (part.empty() || ec != std::errc() || end != part.data() + part.size() || !std::isfinite(v)) {
                fail(name, g, e, "'" + t + "' is not a list of " + std::to_string(N) + " finite numbers");
            }
            out[i] = v;
            start = sep + 1;
        }
        return out;
    }

    [[noreturn]] void fail(const char* name, uint16_t g, uint16_t e, const std::string& what) const {
        throw file_error(source_, std::string("DICOM ") + name + " " + tag_text(g, e) + " " + what);
    }

private:
    const gdcm::DataSet& ds_;
    const std::string& source_;
    gdcm::StringFilter filter_;
};

// A public element whose VR contradicts the dictionary (RescaleSlope as US, say): GDCM's image
// reader asserts on it (found by fuzz_dicom), so it is an error here first.
void check_vrs(const gdcm::DataSet& ds, const std::string& source) {
    const gdcm::Dicts& dicts = gdcm::Global::GetInstance().GetDicts();
    for (const gdcm::DataElement& de : ds.GetDES()) {
        const gdcm::Tag& tag = de.GetTag();
        if (tag.IsPrivate() || de.GetVR() == gdcm::VR::INVALID) continue;  // implicit VR: no claim
        const gdcm::VR expected = dicts.GetDictEntry(tag).GetVR();
        if (expected == gdcm::VR::INVALID || expected.Compatible(de.GetVR())) continue;
        throw file_error(source, "DICOM element " + tag_text(tag.GetGroup(), tag.GetElement()) +
                                     " has VR " + gdcm::VR::GetVRString(de.GetVR()) + ", the standard says " +
                                     gdcm::VR::GetVRString(expected));
    }
}

void read_header_fields(const gdcm::File& file, DicomSlice& s) {
    const Fields f(file, s.source);
    s.series_uid = f.text(0x0020, 0x000E);
    s.series_description = f.text(0x0008, 0x103E);
    s.modality = f.text(0x0008, 0x0060);
    s.series_number = f.integer("SeriesNumber", 0x0020, 0x0011);
    s.instance_number = f.integer("InstanceNumber", 0x0020, 0x0013);

    const int64_t samples = f.integer("SamplesPerPixel", 0x0028, 0x0002).value_or(1);
    if (samples != 1) {
        f.fail("SamplesPerPixel", 0x0028, 0x0002,
               "is " + std::to_string(samples) + "; voltex reads grayscale images (1 sample) only");
    }
    const std::string photometric = f.text(0x0028, 0x0004);
    if (!photometric.empty() && photometric != "MONOCHROME2" && photometric != "MONOCHROME1") {
        f.fail("PhotometricInterpretation", 0x0028, 0x0004,
               "is '" + photometric + "'; voltex reads MONOCHROME1 and MONOCHROME2 only");
    }
    const int64_t frames = f.integer("NumberOfFrames", 0x0028, 0x0008).value_or(1);
    if (frames != 1) {
        f.fail("NumberOfFrames", 0x0028, 0x0008,
               "is " + std::to_string(frames) +
                   "; multi-frame (enhanced) images are not supported, only one slice per file");
    }

    const int64_t rows = f.required_integer("Rows", 0x0028, 0x0010);
    const int64_t columns = f.required_integer("Columns", 0x0028, 0x0011);
    check_dims({columns, rows, 1}, s.source);
    s.rows = uint32_t(rows);
    s.columns = uint32_t(columns);

    const int64_t allocated = f.required_integer("BitsAllocated", 0x0028, 0x0100);
    if (allocated != 8 && allocated != 16) {
        f.fail("BitsAllocated", 0x0028, 0x0100,
               "is " + std::to_string(allocated) + "; voltex reads 8- and 16-bit pixel data");
    }
    const int64_t stored = f.integer("BitsStored", 0x0028, 0x0101).value_or(allocated);
    if (stored < 1 || stored > allocated) {
        f.fail("BitsStored", 0x0028, 0x0101,
               "is " + std::to_string(stored) + "; it must be 1 to BitsAllocated (" +
                   std::to_string(allocated) + ")");
    }
    const int64_t high_bit = f.integer("HighBit", 0x0028, 0x0102).value_or(stored - 1);
    if (high_bit != stored - 1) {
        f.fail("HighBit", 0x0028, 0x0102,
               "is " + std::to_string(high_bit) + "; voltex reads pixel data with HighBit = "
               "BitsStored - 1 (" + std::to_string(stored - 1) + ") only");
    }
    const int64_t representation = f.integer("PixelRepresentation", 0x0028, 0x0103).value_or(0);
    if (representation != 0 && representation != 1) {
        f.fail("PixelRepresentation", 0x0028, 0x0103,
               "is " + std::to_string(representation) + "; it must be 0 (unsigned) or 1 (signed)");
    }
    s.bits_allocated = int(allocated);
    s.bits_stored = int(stored);
    s.is_signed = representation == 1;

    s.orientation = f.decimals<6>("ImageOrientationPatient", 0x0020, 0x0037);
    s.position = f.decimals<3>("ImagePositionPatient", 0x0020, 0x0032);
    s.pixel_spacing = f.decimals<2>("PixelSpacing", 0x0028, 0x0030);
    if (s.pixel_spacing && !((*s.pixel_spacing)[0] > 0 && (*s.pixel_spacing)[1] > 0)) {
        f.fail("PixelSpacing", 0x0028, 0x0030, "must hold two positive numbers");
    }
    const auto slope = f.decimals<1>("RescaleSlope", 0x0028, 0x1053);
    const auto intercept = f.decimals<1>("RescaleIntercept", 0x0028, 0x1052);
    // One without the other is not DICOM, and GDCM's image reader asserts on it.
    if (slope.has_value() != intercept.has_value()) {
        if (!slope) f.fail("RescaleSlope", 0x0028, 0x1053, "is missing while RescaleIntercept is given");
        f.fail("RescaleIntercept", 0x0028, 0x1052, "is missing while RescaleSlope is given");
    }
    if (slope) {
        if ((*slope)[0] == 0) f.fail("RescaleSlope", 0x0028, 0x1053, "is 0");
        s.slope = (*slope)[0];
        s.intercept = (*intercept)[0];
    }
}

// Stored samples (host order from GDCM) to floats, not rescaled (exact: at most 16 bits). Bits
// above BitsStored may hold overlays or garbage, so they are masked off and signed values
// sign-extended from there.
void convert_pixels(const std::vector<char>& buffer, DicomSlice& s) {
    const std::size_t count = std::size_t(s.rows) * s.columns;
    s.values.resize(count);
    const uint32_t mask = (1u << s.bits_stored) - 1u;  // bits_stored is 1..16
    const uint32_t sign = 1u << (s.bits_stored - 1);
    for (std::size_t i = 0; i < count; ++i) {
        uint32_t raw = 0;
        if (s.bits_allocated == 8) {
            raw = static_cast<uint8_t>(buffer[i]);
        } else {
            uint16_t v = 0;
            std::memcpy(&v, buffer.data() + 2 * i, 2);
            raw = v;
        }
        raw &= mask;
        const double stored = s.is_signed && (raw & sign) ? double(raw) - double(mask) - 1.0 : double(raw);
        s.values[i] = static_cast<float>(stored);
    }
}

// Rows x Columns is only a claim: the pixel data must hold it (native), or could (compressed),
// before anyone allocates for it. Checked on the header pass too, so a series reader can size
// its volume from headers that passed.
void check_pixel_data_size(const DicomStructure& structure, const DicomSlice& s) {
    const uint64_t expected = uint64_t(s.rows) * s.columns * uint64_t(s.bits_allocated / 8);
    if (structure.encapsulated) {
        check_decoded_size(expected, structure.pixel_data_bytes, s.source);
    } else if (structure.pixel_data_bytes < expected) {
        throw file_error(s.source, "DICOM PixelData (7FE0,0010) holds " +
                                       std::to_string(structure.pixel_data_bytes) +
                                       " bytes, Rows x Columns x BitsAllocated need " +
                                       std::to_string(expected));
    }
}

// The stored pixels of `pixel_data`, host byte order. Native data is copied straight from the
// element; compressed data goes to GDCM's codec through an Image built from the fields checked
// above. GDCM's own ImageReader is not used: it interprets the whole dataset again (icons,
// overlays, palettes, recognition codes) and asserts on much of what a hostile file can hold.
std::vector<char> stored_pixels(const gdcm::DataElement& pixel_data, std::span<const uint8_t> bytes,
                                const DicomStructure& structure, const DicomSlice& s) {
    const uint64_t expected = uint64_t(s.rows) * s.columns * uint64_t(s.bits_allocated / 8);
    if (!structure.encapsulated) {
        const gdcm::ByteValue* value = pixel_data.GetByteValue();
        if (!value || value->GetLength() < expected) {
            throw file_error(s.source, "DICOM PixelData (7FE0,0010) holds " +
                                           std::to_string(structure.pixel_data_bytes) +
                                           " bytes, Rows x Columns x BitsAllocated need " +
                                           std::to_string(expected));
        }
        std::vector<char> pixels(value->GetPointer(), value->GetPointer() + expected);
        // GDCM swaps OW values of big-endian files to host order as it reads them, not OB.
        const bool big = s.transfer_syntax == "1.2.840.10008.1.2.2";
        if (big && s.bits_allocated == 16 && pixel_data.GetVR() != gdcm::VR::OW) {
            for (std::size_t i = 0; i + 1 < pixels.size(); i += 2) std::swap(pixels[i], pixels[i + 1]);
        }
        return pixels;
    }

    std::vector<uint8_t> codestream;
    for (const auto& [offset, length] : structure.fragments) {
        codestream.insert(codestream.end(), bytes.begin() + std::ptrdiff_t(offset),
                          bytes.begin() + std::ptrdiff_t(offset + length));
    }
    check_codestream(codestream, s.transfer_syntax, s.columns, s.rows, s.bits_allocated, s.source);
    gdcm::Image image;
    image.SetNumberOfDimensions(2);
    image.SetDimension(0, s.columns);
    image.SetDimension(1, s.rows);
    const auto bits = static_cast<unsigned short>(s.bits_allocated);
    const auto stored = static_cast<unsigned short>(s.bits_stored);
    image.SetPixelFormat(gdcm::PixelFormat(1, bits, stored, static_cast<unsigned short>(stored - 1),
                                           s.is_signed ? 1 : 0));
    image.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
    image.SetTransferSyntax(gdcm::TransferSyntax::GetTSType(s.transfer_syntax.c_str()));
    image.SetDataElement(pixel_data);
    if (image.GetBufferLength() != expected) {
        throw file_error(s.source, "GDCM's pixel format does not match the header fields");
    }
    std::vector<char> pixels(expected);
    if (!image.GetBuffer(pixels.data())) {
        throw file_error(s.source, "cannot decode the pixel data (transfer syntax " +
                                       s.transfer_syntax + ")");
    }
    return pixels;
}

}  // namespace

DicomSlice read_dicom_slice(std::span<const uint8_t> bytes, const std::string& source,
                            bool decode_pixels) {
    silence_gdcm();
    DicomSlice s;
    s.source = source;
    const DicomStructure structure = check_dicom_structure(bytes, source);
    s.transfer_syntax = structure.transfer_syntax;
    s.has_pixel_data = structure.has_pixel_data;
    try {
        if (!s.has_pixel_data) return s;
        SpanBuffer buffer(bytes);
        std::istream in(&buffer);
        gdcm::Reader reader;
        reader.SetStream(in);
        const gdcm::Tag pixel_tag(0x7FE0, 0x0010);
        if (!(decode_pixels ? reader.Read() : reader.ReadUpToTag(pixel_tag))) {
            throw file_error(source, "GDCM cannot parse the DICOM data set");
        }
        const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
        check_vrs(ds, source);
        read_header_fields(reader.GetFile(), s);
        check_pixel_data_size(structure, s);
        if (decode_pixels) {
            if (!ds.FindDataElement(pixel_tag)) throw file_error(source, "GDCM finds no PixelData (7FE0,0010)");
            convert_pixels(stored_pixels(ds.GetDataElement(pixel_tag), bytes, structure, s), s);
        }
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        // GDCM throws for structures it cannot make sense of; that is a bad file, not a bug.
        throw file_error(source, std::string("GDCM cannot parse it: ") + e.what());
    }
    return s;
}

}  // namespace voltex
