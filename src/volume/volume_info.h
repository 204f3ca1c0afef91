// Human-readable summary of a volume (`voltex info`) and the value histogram the viewer's
// transfer-function editor draws behind its curves.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "volume/volume.h"

namespace voltex {

// Counts of voxels in `bins` equal-width bins over [range.min, range.max]; a value equal to
// range.max goes into the last bin, values outside the range (and NaN/Inf) are not counted.
// A range with min == max puts every voxel equal to it into bin 0. Throws voltex::Error for
// bins < 1 or a range with min > max.
std::vector<uint64_t> histogram(const Volume& v, int bins, ValueRange range);

// Multi-line text, one "label: value" per line: file, dims, type, spacing, origin, physical
// size, value range, mean, share of voxels at the minimum, then a text histogram over the
// value range with counts and bars of '#' (bar length linear in the count, any non-empty bin
// gets at least one '#' so that sparse bins stay visible next to a huge background bin).
std::string describe_volume(const Volume& v, int histogram_bins = 16);

}  // namespace voltex
