// DICOM series: list the files, group by series, order by position, check the geometry, then
// decode each slice into the volume.
#include "volume/dicom_reader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <type_traits>
#include <variant>

#include "util/error.h"
#include "volume/dicom_slice.h"
#include "volume/dicom_structure.h"
#include "volume/file_bytes.h"
#include "volume/folder_files.h"

namespace fs = std::filesystem;

namespace voltex {
namespace {

// One slice file is at most this big (a 16384 x 16384 16-bit slice is 512 MiB).
constexpr std::size_t kMaxFileBytes = std::size_t(1) << 30;

constexpr double kOrientationTolerance = 1e-3;   // per direction-cosine component
constexpr double kGapTolerance = 0.01;           // of the median gap
constexpr double kSpacingTolerance = 0.01;       // of the first slice's PixelSpacing
constexpr double kSamePosition = 1e-3;           // mm along the normal
constexpr double kTiltTolerance = 0.05;          // pixels of in-plane shift, over the series

using Vec3 = std::array<double, 3>;

Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 minus(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

std::string mm(double v) {
    std::ostringstream s;
    s.precision(4);
    s << v << " mm";
    return s.str();
}

std::string name_of(const std::string& path) { return fs::path(path).filename().string(); }

// The regular files of `folder` that start like DICOM Part 10 files, sorted by name.
std::vector<std::string> dicom_files(const std::string& folder) {
    std::vector<std::string> files;
    for (const std::string& path : regular_files(folder)) {
        const BytesPrefix head = read_file_prefix(path, 132, Gunzip::Never);
        if (has_dicom_magic(head.bytes)) files.push_back(path);
    }
    std::sort(files.begin(), files.end());
    return files;
}

DicomSlice read_slice(const std::string& path, bool decode_pixels) {
    const std::vector<uint8_t> bytes = read_file_bytes(path, kMaxFileBytes, Gunzip::Never);
    return read_dicom_slice(bytes, path, decode_pixels);
}

struct Series {
    DicomSeriesInfo info;
    std::vector<DicomSlice> slices;  // headers only
};

std::vector<Series> group_series(const std::string& folder) {
    std::map<std::string, Series> by_uid;
    for (const std::string& file : dicom_files(folder)) {
        DicomSlice s = read_slice(file, false);
        if (!s.has_pixel_data) continue;  // DICOMDIR, reports, presentation states
        Series& series = by_uid[s.series_uid];
        if (series.slices.empty()) {
            series.info.uid = s.series_uid;
            series.info.description = s.series_description;
            series.info.modality = s.modality;
            series.info.number = s.series_number;
            series.info.rows = s.rows;
            series.info.columns = s.columns;
            series.info.first_file = file;
        }
        ++series.info.slices;
        series.slices.push_back(std::move(s));
    }
    std::vector<Series> out;
    for (auto& [uid, series] : by_uid) out.push_back(std::move(series));
    std::stable_sort(out.begin(), out.end(), [](const Series& a, const Series& b) {
        const int64_t na = a.info.number.value_or(std::numeric_limits<int64_t>::max());
        const int64_t nb = b.info.number.value_or(std::numeric_limits<int64_t>::max());
        return na < nb;
    });
    return out;
}

std::string listing(const std::vector<Series>& all) {
    std::string text;
    for (std::size_t i = 0; i < all.size(); ++i) {
        const DicomSeriesInfo& s = all[i].info;
        if (i > 0) text += "; ";
        text += "[" + std::to_string(i + 1) + "] " + (s.uid.empty() ? "<no SeriesInstanceUID>" : s.uid);
        if (!s.description.empty()) text += " '" + s.description + "'";
        if (!s.modality.empty()) text += " " + s.modality;
        text += ", " + std::to_string(s.slices) + " slices of " + std::to_string(s.columns) + "x" +
                std::to_string(s.rows);
    }
    return text;
}

bool all_digits(const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

Series choose(std::vector<Series> all, const std::string& folder, const std::string& wanted,
              const std::optional<std::string>& uid_of_file) {
    if (all.empty()) throw file_error(folder, "no DICOM image files (with pixel data) in this folder");
    auto by_uid = [&](const std::string& uid) {
        return std::find_if(all.begin(), all.end(), [&](const Series& s) { return s.info.uid == uid; });
    };
    if (!wanted.empty()) {
        if (auto it = by_uid(wanted); it != all.end()) return std::move(*it);
        if (all_digits(wanted) && wanted.size() < 10) {
            const std::size_t index = std::stoul(wanted);
            if (index >= 1 && index <= all.size()) return std::move(all[index - 1]);
        }
        throw file_error(folder, "--series " + wanted + ": no such series UID or index; the folder holds " +
                                     listing(all));
    }
    if (uid_of_file) {
        if (auto it = by_uid(*uid_of_file); it != all.end()) return std::move(*it);
    }
    if (all.size() == 1) return std::move(all[0]);
    throw file_error(folder, std::to_string(all.size()) +
                                 " DICOM series in this folder; choose one with --series UID or "
                                 "--series N: " + listing(all));
}

// The same pixel layout in every slice, or an error naming the first one that differs.
void check_same_layout(const std::vector<DicomSlice>& slices) {
    const DicomSlice& a = slices.front();
    for (const DicomSlice& b : slices) {
        auto differ = [&](const std::string& field, const std::string& va, const std::string& vb) {
            throw file_error(b.source, "DICOM " + field + " is " + vb + " but " + va + " in " +
                                           name_of(a.source) + "; one series must not mix them");
        };
        if (a.rows != b.rows || a.columns != b.columns) {
            differ("Columns x Rows", std::to_string(a.columns) + "x" + std::to_string(a.rows),
                   std::to_string(b.columns) + "x" + std::to_string(b.rows));
        }
        if (a.bits_allocated != b.bits_allocated) {
            differ("BitsAllocated", std::to_string(a.bits_allocated), std::to_string(b.bits_allocated));
        }
        if (a.bits_stored != b.bits_stored) {
            differ("BitsStored", std::to_string(a.bits_stored), std::to_string(b.bits_stored));
        }
        if (a.is_signed != b.is_signed) {
            differ("PixelRepresentation", a.is_signed ? "1" : "0", b.is_signed ? "1" : "0");
        }
        if (a.pixel_spacing.has_value() != b.pixel_spacing.has_value()) {
            differ("PixelSpacing", a.pixel_spacing ? "given" : "missing", b.pixel_spacing ? "given" : "missing");
        }
        if (a.pixel_spacing) {
            for (int i = 0; i < 2; ++i) {
                const double pa = (*a.pixel_spacing)[i], pb = (*b.pixel_spacing)[i];
                if (std::abs(pa - pb) > kSpacingTolerance * pa) differ("PixelSpacing", mm(pa), mm(pb));
            }
        }
    }
}

// Where each slice goes: its place in z order and its in-plane shift against the first.
struct Geometry {
    std::vector<std::size_t> order;       // indices into slices, ascending along the normal
    std::array<double, 3> spacing{1, 1, 1};
    std::array<double, 3> origin{0, 0, 0};
    std::vector<std::array<double, 2>> shift;  // per ordered slice: (columns, rows) in pixels
    bool resample = false;
    std::optional<glm::dmat4> index_to_patient;  // DICOM's patient space is LPS already
};

// Columns: the row direction times the column spacing, the column direction times the row
// spacing, the slice normal times the slice gap; the first voxel's centre.
glm::dmat4 patient_frame(const Vec3& r, const Vec3& c, const Vec3& n, const Vec3& p0, const std::array<double, 3>& spacing) {
    glm::dmat4 m(1.0);
    for (int row = 0; row < 3; ++row) {
        m[0][row] = r[row] * spacing[0];
        m[1][row] = c[row] * spacing[1];
        m[2][row] = n[row] * spacing[2];
        m[3][row] = p0[row];
    }
    return m;
}

Vec3 row_direction(const DicomSlice& s) { return {(*s.orientation)[0], (*s.orientation)[1], (*s.orientation)[2]}; }
Vec3 column_direction(const DicomSlice& s) { return {(*s.orientation)[3], (*s.orientation)[4], (*s.orientation)[5]}; }

Geometry geometry(const std::vector<DicomSlice>& slices, const std::string& source, const WarningSink& warn) {
    const DicomSlice& first = slices.front();
    Geometry g;
    if (first.pixel_spacing) {
        g.spacing[0] = (*first.pixel_spacing)[1];  // PixelSpacing is (between rows, between columns)
        g.spacing[1] = (*first.pixel_spacing)[0];
    } else {
        warn(source + ": DICOM PixelSpacing (0028,0030) is missing; 1 mm pixels assumed");
    }
    g.order.resize(slices.size());
    for (std::size_t i = 0; i < slices.size(); ++i) g.order[i] = i;
    g.shift.assign(slices.size(), {0.0, 0.0});
    if (slices.size() == 1) {
        if (first.position && first.orientation) {
            const Vec3 p = *first.position;
            const Vec3 r = row_direction(first), c = column_direction(first);
            g.origin = {dot(p, r) - 0.5 * g.spacing[0], dot(p, c) - 0.5 * g.spacing[1],
                        dot(p, cross(r, c)) - 0.5 * g.spacing[2]};
            g.index_to_patient = patient_frame(r, c, cross(r, c), p, g.spacing);
        }
        return g;
    }

    for (const DicomSlice& s : slices) {
        if (!s.orientation) {
            throw file_error(s.source, "DICOM ImageOrientationPatient (0020,0037) is missing; "
                                       "the slices cannot be ordered");
        }
        if (!s.position) {
            throw file_error(s.source, "DICOM ImagePositionPatient (0020,0032) is missing; "
                                       "the slices cannot be ordered");
        }
        for (int i = 0; i < 6; ++i) {
            if (std::abs((*s.orientation)[i] - (*first.orientation)[i]) > kOrientationTolerance) {
                throw file_error(s.source, "DICOM ImageOrientationPatient (0020,0037) differs from " +
                                               name_of(first.source) +
                                               "'s (by more than 1e-3); one series must not mix "
                                               "orientations");
            }
        }
    }
    const Vec3 r = row_direction(first), c = column_direction(first);
    const Vec3 n = cross(r, c);
    if (std::abs(dot(r, r) - 1) > 0.01 || std::abs(dot(c, c) - 1) > 0.01 || std::abs(dot(r, c)) > 0.01) {
        throw file_error(first.source, "DICOM ImageOrientationPatient (0020,0037) is not two "
                                       "perpendicular unit vectors");
    }

    std::vector<double> along(slices.size());
    for (std::size_t i = 0; i < slices.size(); ++i) along[i] = dot(*slices[i].position, n);
    std::stable_sort(g.order.begin(), g.order.end(), [&](std::size_t a, std::size_t b) { return along[a] < along[b]; });

    std::vector<double> gaps;
    for (std::size_t k = 1; k < g.order.size(); ++k) {
        const double gap = along[g.order[k]] - along[g.order[k - 1]];
        if (gap < kSamePosition) {
            throw file_error(slices[g.order[k]].source,
                             "lies at the same position along the slice normal as " +
                                 name_of(slices[g.order[k - 1]].source) +
                                 " (" + mm(along[g.order[k]]) + "); the series holds more than one "
                                 "acquisition (pick the files of one, or use --series)");
        }
        gaps.push_back(gap);
    }
    std::vector<double> sorted = gaps;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = sorted[sorted.size() / 2];
    for (std::size_t k = 0; k < gaps.size(); ++k) {
        if (std::abs(gaps[k] - median) <= kGapTolerance * median) continue;
        const std::string a = name_of(slices[g.order[k]].source);
        const std::string b = name_of(slices[g.order[k + 1]].source);
        const double ratio = gaps[k] / median;
        const double whole = std::round(ratio);
        if (whole >= 2 && std::abs(ratio - whole) < 0.1) {
            throw file_error(source, "slice missing: the gap between " + a + " and " + b + " is " +
                                         mm(gaps[k]) + ", " + std::to_string(int64_t(whole)) +
                                         " times the usual " + mm(median) + " (" +
                                         std::to_string(int64_t(whole) - 1) + " slice(s) missing?)");
        }
        throw file_error(source, "uneven slice gaps: " + a + " to " + b + " is " + mm(gaps[k]) +
                                     ", the median gap is " + mm(median) +
                                     " (gaps must agree within 1 %)");
    }
    g.spacing[2] = median;

    const Vec3 p0 = *slices[g.order[0]].position;
    double most = 0;
    for (std::size_t k = 0; k < g.order.size(); ++k) {
        const Vec3 d = minus(*slices[g.order[k]].position, p0);
        g.shift[k] = {dot(d, r) / g.spacing[0], dot(d, c) / g.spacing[1]};
        most = std::max({most, std::abs(g.shift[k][0]), std::abs(g.shift[k][1])});
    }
    if (most > kTiltTolerance) {
        g.resample = true;
        const Vec3 d = minus(*slices[g.order.back()].position, p0);
        const double normal = dot(d, n);
        const Vec3 in_plane = minus(d, {normal * n[0], normal * n[1], normal * n[2]});
        const double degrees = std::atan2(std::sqrt(dot(in_plane, in_plane)), normal) * 180.0 / std::numbers::pi;
        std::ostringstream angle;
        angle.precision(3);
        angle << degrees;
        warn(source + ": slices shift within their plane along the series (gantry tilt of " +
             angle.str() + " degrees); resampled onto a rectangular grid, edge voxels filled "
             "with each slice's minimum");
    } else {
        for (auto& s : g.shift) s = {0.0, 0.0};
    }
    g.origin = {dot(p0, r) - 0.5 * g.spacing[0], dot(p0, c) - 0.5 * g.spacing[1],
                along[g.order[0]] - 0.5 * g.spacing[2]};
    g.index_to_patient = patient_frame(r, c, n, p0, g.spacing);
    return g;
}

// Slice `in` (columns x rows) sampled at (x - shift) bilinearly, into `out`.
void resample_slice(const std::vector<float>& in, uint32_t columns, uint32_t rows,
                    const std::array<double, 2>& shift, float* out) {
    const float fill = *std::min_element(in.begin(), in.end());
    auto at = [&](int64_t x, int64_t y) -> double {
        if (x < 0 || y < 0 || x >= int64_t(columns) || y >= int64_t(rows)) return fill;
        return in[std::size_t(y) * columns + std::size_t(x)];
    };
    for (uint32_t y = 0; y < rows; ++y) {
        const double sy = double(y) - shift[1];
        const double fy = std::floor(sy);
        const double ty = sy - fy;
        for (uint32_t x = 0; x < columns; ++x) {
            const double sx = double(x) - shift[0];
            const double fx = std::floor(sx);
            const double tx = sx - fx;
            const auto ix = int64_t(fx), iy = int64_t(fy);
            const double top = at(ix, iy) * (1 - tx) + at(ix + 1, iy) * tx;
            const double bottom = at(ix, iy + 1) * (1 - tx) + at(ix + 1, iy + 1) * tx;
            out[std::size_t(y) * columns + x] = static_cast<float>(top * (1 - ty) + bottom * ty);
        }
    }
}

// How the series is held: its stored type with the slices' one rescale as the transform, or
// f32 values with each slice's own rescale applied when slices disagree (rare, but legal).
struct Storage {
    VoxelType type = VoxelType::F32;
    Rescale rescale;
};

Storage storage_of(const std::vector<DicomSlice>& slices) {
    const DicomSlice& first = slices.front();
    for (const DicomSlice& s : slices)
        if (s.slope != first.slope || s.intercept != first.intercept) return {};
    const bool eight = first.bits_allocated == 8;
    const VoxelType type = first.is_signed ? (eight ? VoxelType::I8 : VoxelType::I16)
                                           : (eight ? VoxelType::U8 : VoxelType::U16);
    return {type, {first.slope, first.intercept}};
}

}  // namespace

std::vector<DicomSeriesInfo> list_dicom_series(const std::string& folder) {
    std::vector<DicomSeriesInfo> out;
    for (Series& s : group_series(folder)) out.push_back(s.info);
    return out;
}

Volume read_dicom_series(const std::string& path, const std::string& series, const WarningSink& warn) {
    std::error_code ec;
    const bool is_folder = fs::is_directory(path, ec);
    const std::string folder = is_folder ? path : fs::path(path).parent_path().string();
    std::optional<std::string> uid_of_file;
    if (!is_folder) {
        const DicomSlice s = read_slice(path, false);
        if (!s.has_pixel_data) throw file_error(path, "DICOM file without pixel data (not an image)");
        uid_of_file = s.series_uid;
    }
    Series chosen = choose(group_series(folder.empty() ? "." : folder), path, series, uid_of_file);
    const std::vector<DicomSlice>& slices = chosen.slices;
    check_same_layout(slices);
    const Geometry g = geometry(slices, path, warn);

    const DicomSlice& first = slices.front();
    check_dims({first.columns, first.rows, int64_t(slices.size())}, path);
    Volume v;
    v.dims = {first.columns, first.rows, uint32_t(slices.size())};
    v.spacing = g.spacing;
    v.origin = g.origin;
    v.index_to_patient = g.index_to_patient;
    v.source = path;
    const std::size_t per_slice = std::size_t(first.columns) * first.rows;
    const Storage storage = storage_of(slices);
    allocate_samples(v, storage.type);
    v.rescale = storage.rescale;
    std::vector<float> shifted(g.resample ? per_slice : 0);
    for (std::size_t k = 0; k < g.order.size(); ++k) {
        const DicomSlice& header = slices[g.order[k]];
        const DicomSlice s = read_slice(header.source, true);
        if (s.rows != header.rows || s.columns != header.columns || s.bits_allocated != header.bits_allocated ||
            s.is_signed != header.is_signed || s.slope != header.slope || s.intercept != header.intercept) {
            throw file_error(s.source, "changed while it was being read");
        }
        const std::vector<float>* stored = &s.values;
        if (g.resample) {
            resample_slice(s.values, s.columns, s.rows, g.shift[k], shifted.data());
            stored = &shifted;
        }
        // Interpolated values between integers are rounded: an integer volume holds only what
        // its type stores.
        std::visit(
            [&](auto& out) {
                using T = typename std::decay_t<decltype(out)>::value_type;
                T* dst = out.data() + k * per_slice;
                if constexpr (std::is_same_v<T, float>) {
                    for (std::size_t i = 0; i < per_slice; ++i) dst[i] = float((*stored)[i] * s.slope + s.intercept);
                } else {
                    for (std::size_t i = 0; i < per_slice; ++i) dst[i] = T(representable((*stored)[i], storage.type));
                }
            },
            v.samples);
    }
    check_finite_values(v);
    return v;
}

}  // namespace voltex
