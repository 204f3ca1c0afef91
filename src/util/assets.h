// Where the project's assets/ folder is: $VOLTEX_ASSETS, then beside the executable
// (../assets, ../../assets for a build folder inside the source tree, ../share/voltex/assets),
// then the source tree the binary was built from.
#pragma once
#include <string>

namespace voltex {

std::string assets_dir();
std::string asset_path(const std::string& relative);  // throws voltex::Error if missing

}  // namespace voltex
