// The regular files of a folder, for the readers of multi-file volumes (DICOM series, TIFF
// stacks), which then keep the files that start like theirs.
#pragma once
#include <string>
#include <vector>

namespace voltex {

// Paths of the regular files directly in `folder`, in directory order. Throws voltex::Error
// "FOLDER: cannot list the folder: ..." when it cannot be read.
std::vector<std::string> regular_files(const std::string& folder);

}  // namespace voltex
