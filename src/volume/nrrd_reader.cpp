// NRRD reading: parse the text header, validate every field voltex relies on, then read
// exactly the bytes the header promises from the attached or detached data.
#include "volume/nrrd_reader.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "util/error.h"
#include "volume/file_bytes.h"
#include "volume/raw_reader.h"

namespace voltex {
namespace {

// A header longer than this is not a header (real ones are a few hundred bytes; key/value
// pairs can add some).
constexpr std::size_t kMaxHeaderBytes = std::size_t(1) << 20;

using Vec3 = std::array<double, 3>;

struct NrrdHeader {
    std::optional<VoxelType> type;
    std::optional<int64_t> dimension;
    std::vector<int64_t> sizes;
    std::optional<bool> gzip;  // encoding
    std::optional<bool> big_endian;
    std::optional<Vec3> spacings;
    std::optional<std::array<std::optional<Vec3>, 3>> directions;  // nullopt axis: "none"
    std::optional<Vec3> space_origin;
    // "space": the signs that turn its axes into LPS (RAS: -1, -1, 1); empty for spaces with no
    // patient frame (scanner-xyz, 3D-right-handed, ...) or none given.
    std::optional<Vec3> to_lps;
    int64_t byte_skip = 0;
    std::string data_file;     // empty: data attached after the header
    std::size_t data_start = 0;  // attached data: first byte after the blank line
};

[[noreturn]] void field_error(const std::string& path, const std::string& field,
                              const std::string& what) {
    throw file_error(path, "NRRD field '" + field + "': " + what);
}

// "'text'". Built by appending: GCC 12 at -O3 reports a false -Wrestrict for
// "'" + std::string(...) (GCC bug 105329), which -Werror turns into a build failure.
std::string quoted(std::string_view s) {
    std::string q = "'";
    q += s;
    q += "'";
    return q;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
}

std::vector<std::string_view> split_words(std::string_view s) {
    std::vector<std::string_view> words;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
        const std::size_t begin = i;
        while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
        if (i > begin) words.push_back(s.substr(begin, i - begin));
    }
    return words;
}

std::optional<int64_t> parse_int(std::string_view s) {
    int64_t value = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
    return value;
}

// Accepts "nan" too: NRRD writes it for "unknown".
std::optional<double> parse_double(std::string_view s) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    double value = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
    return value;
}

int64_t int_field(const std::string& path, const std::string& field, std::string_view value) {
    const auto v = parse_int(trim(value));
    if (!v) field_error(path, field, "'" + std::string(value) + "' is not an integer");
    return *v;
}

VoxelType type_field(const std::string& path, std::string_view value) {
    // All NRRD spellings of the five types voltex keeps (format spec, "type" field).
    static const std::pair<const char*, VoxelType> kNames[] = {
        {"uchar", VoxelType::U8},           {"unsigned char", VoxelType::U8},
        {"uint8", VoxelType::U8},           {"uint8_t", VoxelType::U8},
        {"signed char", VoxelType::I8},     {"int8", VoxelType::I8},
        {"int8_t", VoxelType::I8},
        {"short", VoxelType::I16},          {"short int", VoxelType::I16},
        {"signed short", VoxelType::I16},   {"signed short int", VoxelType::I16},
        {"int16", VoxelType::I16},          {"int16_t", VoxelType::I16},
        {"ushort", VoxelType::U16},         {"unsigned short", VoxelType::U16},
        {"unsigned short int", VoxelType::U16}, {"uint16", VoxelType::U16},
        {"uint16_t", VoxelType::U16},       {"float", VoxelType::F32},
    };
    const std::string name(trim(value));
    for (const auto& [spelling, type] : kNames) {
        if (name == spelling) return type;
    }
    field_error(path, "type", "'" + name + "' is not supported (u8, i8, i16, u16, f32)");
}

// One "(x,y,z)" vector; spaces inside the parentheses are tolerated.
std::optional<Vec3> parse_vector(std::string_view s) {
    s = trim(s);
    if (s.size() < 2 || s.front() != '(' || s.back() != ')') return std::nullopt;
    s = s.substr(1, s.size() - 2);
    Vec3 v{};
    for (int i = 0; i < 3; ++i) {
        const std::size_t comma = s.find(',');
        if ((i < 2) != (comma != std::string_view::npos)) return std::nullopt;
        const auto x = parse_double(trim(s.substr(0, comma)));
        if (!x || !std::isfinite(*x)) return std::nullopt;
        v[i] = *x;
        s = i < 2 ? s.substr(comma + 1) : std::string_view();
    }
    return v;
}

std::array<std::optional<Vec3>, 3> directions_field(const std::string& path,
                                                    std::string_view value) {
    const std::string field = "space directions";
    std::vector<std::optional<Vec3>> axes;
    std::size_t i = 0;
    while (i < value.size()) {
        if (std::isspace(static_cast<unsigned char>(value[i]))) {
            ++i;
        } else if (value.substr(i, 4) == "none") {
            axes.emplace_back();
            i += 4;
        } else if (value[i] == '(') {
            const std::size_t close = value.find(')', i);
            if (close == std::string_view::npos) field_error(path, field, "missing ')'");
            const auto v = parse_vector(value.substr(i, close - i + 1));
            if (!v) {
                field_error(path, field, quoted(value.substr(i, close - i + 1)) +
                                             " is not a vector of 3 finite numbers");
            }
            axes.push_back(v);
            i = close + 1;
        } else {
            field_error(path, field, "unexpected text '" + std::string(value.substr(i)) + "'");
        }
    }
    if (axes.size() != 3) {
        field_error(path, field, "expected 3 entries, got " + std::to_string(axes.size()));
    }
    return {axes[0], axes[1], axes[2]};
}

void apply_field(NrrdHeader& h, const std::string& path, const std::string& field,
                 std::string_view value) {
    value = trim(value);
    if (field == "type") {
        h.type = type_field(path, value);
    } else if (field == "dimension") {
        h.dimension = int_field(path, field, value);
    } else if (field == "sizes") {
        h.sizes.clear();
        for (auto w : split_words(value)) h.sizes.push_back(int_field(path, field, w));
    } else if (field == "encoding") {
        if (value == "raw") {
            h.gzip = false;
        } else if (value == "gzip" || value == "gz") {
            h.gzip = true;
        } else {
            field_error(path, field, quoted(value) + " is not supported (raw, gzip)");
        }
    } else if (field == "endian") {
        if (value == "little") {
            h.big_endian = false;
        } else if (value == "big") {
            h.big_endian = true;
        } else {
            field_error(path, field, quoted(value) + " is neither little nor big");
        }
    } else if (field == "spacings") {
        const auto words = split_words(value);
        if (words.size() != 3) field_error(path, field, "expected 3 numbers");
        Vec3 s{};
        for (int i = 0; i < 3; ++i) {
            const auto x = parse_double(words[i]);
            if (!x) field_error(path, field, "'" + std::string(words[i]) + "' is not a number");
            s[i] = *x;
        }
        h.spacings = s;
    } else if (field == "space directions") {
        h.directions = directions_field(path, value);
    } else if (field == "space") {
        const std::string s(value);
        if (s == "left-posterior-superior" || s == "LPS") h.to_lps = Vec3{1, 1, 1};
        else if (s == "right-anterior-superior" || s == "RAS") h.to_lps = Vec3{-1, -1, 1};
        else if (s == "left-anterior-superior" || s == "LAS") h.to_lps = Vec3{1, -1, 1};
    } else if (field == "space origin") {
        const auto v = parse_vector(value);
        if (!v) field_error(path, field, "'" + std::string(value) + "' is not a vector (x,y,z)");
        h.space_origin = v;
    } else if (field == "byte skip") {
        h.byte_skip = int_field(path, field, value);
        if (h.byte_skip < -1) field_error(path, field, "must be -1 or more");
    } else if (field == "line skip") {
        if (int_field(path, field, value) != 0) field_error(path, field, "is not supported");
    } else if (field == "data file" || field == "datafile") {
        const auto words = split_words(value);
        if (!words.empty() && words[0] == "LIST") {
            field_error(path, field, "multi-file data (LIST) is not supported");
        }
        if (words.size() >= 3 && value.find('%') != std::string_view::npos) {
            field_error(path, field, "multi-file data (a %d pattern) is not supported");
        }
        h.data_file = std::string(value);
    }
    // Other fields (content, kinds, centers, units, thicknesses, ...) do not change how
    // voltex reads or places the volume.
}

// Parses the header at the start of `text`. Sets data_start when a blank line ends it.
NrrdHeader parse_header(const std::string& path, const BytesPrefix& start) {
    const std::string_view text(reinterpret_cast<const char*>(start.bytes.data()),
                                start.bytes.size());
    if (starts_with_gzip_magic(start.bytes)) {
        throw file_error(path, "is gzip-compressed as a whole; NRRD keeps its header plain "
                               "(use 'encoding: gzip' for the data)");
    }
    if (text.size() < 8 || text.substr(0, 7) != "NRRD000" || text[7] < '1' || text[7] > '5') {
        throw file_error(path, "not a NRRD file (it does not start with NRRD0001..NRRD0005)");
    }

    NrrdHeader h;
    std::size_t pos = 0;
    bool first_line = true;
    bool ended = false;
    while (pos < text.size()) {
        const std::size_t nl = text.find('\n', pos);
        if (nl == std::string_view::npos) {
            if (start.more_follows) break;  // cut off by the read limit: reported below
            // The file ends without a blank line: fine for a detached header.
        }
        const std::size_t line_end = nl == std::string_view::npos ? text.size() : nl;
        std::string_view line = text.substr(pos, line_end - pos);
        pos = nl == std::string_view::npos ? text.size() : nl + 1;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (first_line) {
            first_line = false;
            continue;  // the magic, checked above
        }
        if (line.empty()) {
            ended = true;
            h.data_start = pos;
            break;
        }
        if (line.front() == '#') continue;
        if (line.find(":=") != std::string_view::npos &&
            line.find(": ") > line.find(":=")) {
            continue;  // key/value pair, free text for other tools
        }
        const std::size_t colon = line.find(':');
        if (colon == std::string_view::npos) {
            throw file_error(path, "NRRD header line '" + std::string(line) +
                                       "' is neither a field, a comment nor a blank line");
        }
        std::string field(trim(line.substr(0, colon)));
        std::transform(field.begin(), field.end(), field.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        apply_field(h, path, field, line.substr(colon + 1));
    }
    if (!ended && start.more_follows) {
        throw file_error(path, "NRRD header is longer than " + std::to_string(kMaxHeaderBytes) +
                                   " bytes or lacks the blank line that ends it");
    }
    if (!ended && h.data_file.empty()) {
        throw file_error(path, "NRRD header has no 'data file' field and no blank line "
                               "before attached data");
    }
    return h;
}

void validate(const NrrdHeader& h, const std::string& path) {
    if (!h.type) field_error(path, "type", "missing");
    if (!h.dimension) field_error(path, "dimension", "missing");
    if (*h.dimension != 3) {
        field_error(path, "dimension",
                    std::to_string(*h.dimension) + "; voltex reads 3D volumes only");
    }
    if (h.sizes.size() != 3) {
        field_error(path, "sizes",
                    "expected 3 sizes for dimension 3, got " + std::to_string(h.sizes.size()));
    }
    if (!h.gzip) field_error(path, "encoding", "missing");
    if (voxel_type_size(*h.type) > 1 && !h.big_endian) {
        field_error(path, "endian", std::string("missing (required for ") +
                                        voxel_type_name(*h.type) + " data)");
    }
    if (h.byte_skip == -1 && *h.gzip) {
        field_error(path, "byte skip", "-1 works only with raw encoding");
    }
}

// Reads exactly skip + needed bytes of data (or the last `needed` bytes for byte skip -1).
std::vector<uint8_t> read_data(const NrrdHeader& h, const std::string& data_path,
                               uint64_t file_start, std::size_t needed,
                               const std::string& what) {
    const Gunzip mode = *h.gzip ? Gunzip::Required : Gunzip::Never;
    uint64_t skip = h.byte_skip < 0 ? 0 : static_cast<uint64_t>(h.byte_skip);
    if (h.byte_skip == -1) {
        std::error_code ec;
        const auto size = std::filesystem::file_size(data_path, ec);
        if (ec) throw file_error(data_path, "cannot open: " + ec.message());
        if (size < file_start + needed) {
            throw file_error(data_path, "truncated data: " + what + " need " +
                                            std::to_string(needed) + " bytes, the file holds " +
                                            std::to_string(size - std::min(size, file_start)));
        }
        skip = size - needed - file_start;
    }
    if (skip > std::numeric_limits<std::size_t>::max() - needed) {
        throw file_error(data_path, "byte skip " + std::to_string(skip) + " is too large");
    }
    const std::size_t total = static_cast<std::size_t>(skip) + needed;
    BytesPrefix data = read_exact_content(data_path, total, mode, file_start,
                                          "byte skip " + std::to_string(skip) + " + " + what, "data",
                                          "the header lies about the size");
    data.bytes.erase(data.bytes.begin(), data.bytes.begin() + static_cast<std::ptrdiff_t>(skip));
    return std::move(data.bytes);
}

}  // namespace

Volume read_nrrd(const std::string& path) {
    const BytesPrefix start = read_file_prefix(path, kMaxHeaderBytes, Gunzip::Never);
    const NrrdHeader h = parse_header(path, start);
    validate(h, path);
    const std::array<int64_t, 3> sizes{h.sizes[0], h.sizes[1], h.sizes[2]};
    check_dims(sizes, path);

    const std::size_t count =
        std::size_t(sizes[0]) * std::size_t(sizes[1]) * std::size_t(sizes[2]);
    const std::size_t needed = count * voxel_type_size(*h.type);
    const std::string what = "sizes " + dims_text(sizes) + " of " + voxel_type_name(*h.type);

    std::vector<uint8_t> bytes;
    if (h.data_file.empty()) {
        bytes = read_data(h, path, h.data_start, needed, what);
    } else {
        std::filesystem::path data_path(h.data_file);
        if (data_path.is_relative()) {
            data_path = std::filesystem::path(path).parent_path() / data_path;
        }
        try {
            bytes = read_data(h, data_path.string(), 0, needed, what);
        } catch (const Error& e) {
            // Name the header too: it is the file the user asked for.
            throw file_error(path, std::string("data file: ") + e.what());
        }
    }

    Volume v;
    v.dims = {uint32_t(sizes[0]), uint32_t(sizes[1]), uint32_t(sizes[2])};
    v.source = path;
    if (h.directions) {
        for (int i = 0; i < 3; ++i) {
            const auto& d = (*h.directions)[i];
            const double len = d ? std::hypot((*d)[0], (*d)[1], (*d)[2]) : 0.0;
            v.spacing[i] = len > 0 ? len : 1.0;  // "none" or a zero vector: no physical size
        }
    } else if (h.spacings) {
        for (int i = 0; i < 3; ++i) {
            const double s = std::abs((*h.spacings)[i]);
            v.spacing[i] = std::isfinite(s) && s > 0 ? s : 1.0;  // nan means "unknown"
        }
    }
    if (h.space_origin) {
        for (int i = 0; i < 3; ++i) v.origin[i] = (*h.space_origin)[i] - 0.5 * v.spacing[i];
    }
    // A patient frame: an anatomical space and a direction for every axis (the origin is the
    // centre of the first sample, zero when not given).
    if (h.to_lps && h.directions && (*h.directions)[0] && (*h.directions)[1] && (*h.directions)[2]) {
        glm::dmat4 m(1.0);
        const Vec3 origin = h.space_origin.value_or(Vec3{0, 0, 0});
        for (int row = 0; row < 3; ++row) {
            for (int axis = 0; axis < 3; ++axis) m[axis][row] = (*h.to_lps)[row] * (*(*h.directions)[axis])[row];
            m[3][row] = (*h.to_lps)[row] * origin[row];
        }
        if (std::abs(glm::determinant(glm::dmat3(m))) > 1e-12) v.index_to_patient = m;
    }
    take_samples(std::move(bytes), 0, *h.type, h.big_endian.value_or(false), v);
    check_finite_values(v);
    return v;
}

}  // namespace voltex
