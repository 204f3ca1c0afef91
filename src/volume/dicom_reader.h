// DICOM series: a folder of slice files (or one file of it) read as one Volume.
//
// Slices are ordered by their position along the slice normal (the cross product of the two
// ImageOrientationPatient directions, dotted with ImagePositionPatient), never by file name or
// instance number. Spacing comes from PixelSpacing and the real distance between slice
// positions; RescaleSlope/Intercept are applied (Hounsfield units for CT). A series that would
// come out distorted is an error, not a guess (tolerances below).
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "volume/volume.h"

namespace voltex {

// Receives one-line warnings "PATH: what" about problems voltex corrected (gantry tilt).
using WarningSink = std::function<void(const std::string&)>;

struct DicomSeriesInfo {
    std::string uid;                   // SeriesInstanceUID; empty if the files lack it
    std::string description, modality;
    std::optional<int64_t> number;     // SeriesNumber
    std::size_t slices = 0;            // image files in this series
    uint32_t rows = 0, columns = 0;    // of its first file
    std::string first_file;
};

// The image series in `folder` (not its subfolders), sorted by SeriesNumber, then UID; the
// 1-based position in this list is what `--series N` selects. Throws voltex::Error if a
// DICOM file in it cannot be read.
std::vector<DicomSeriesInfo> list_dicom_series(const std::string& folder);

// Reads the series in folder `path`, or the series of file `path`. `series` picks one when a
// folder holds several: a SeriesInstanceUID, or a 1-based index into list_dicom_series();
// empty: the only series (several: an error that lists them). Checks, each an error naming the
// two files involved:
//   - every slice has the same Rows, Columns, BitsAllocated, BitsStored, PixelRepresentation,
//     and PixelSpacing within 1 %;
//   - every ImageOrientationPatient component within 1e-3 of the first slice's;
//   - no two slices closer than 1e-3 mm along the normal (a series mixing acquisitions);
//   - every gap within 1 % of the median gap: a gap of about k medians is reported as k - 1
//     missing slices, any other as an uneven gap.
// Slices shifted within their plane from one to the next by more than 0.05 pixels in total
// (gantry tilt) are resampled, bilinearly, onto the rectangular grid of the first slice, and
// `warn` is told the tilt angle. The volume's axes are the row direction, the column direction
// and the normal; origin is the first slice's position in those axes.
Volume read_dicom_series(const std::string& path, const std::string& series,
                         const WarningSink& warn);

}  // namespace voltex
