// Writing a file so that it is either complete or not there at all.
//
// The content goes to "PATH.tmp-<random>" in the target's folder and is renamed over PATH
// at the end; a rename within one folder replaces the target in one step, so a reader (a
// later benchmark, a cache lookup, a test comparing images) never sees half a file, and a
// failed or interrupted write leaves the old file as it was. Durability across power loss
// (fsync) is not a goal: everything voltex writes can be made again.
#pragma once
#include <cstdint>
#include <functional>
#include <ostream>
#include <span>
#include <string>

namespace voltex {

// Calls `writer` with a binary stream on the temporary file, then renames it to `path`.
// If the writer throws, or writing, closing or renaming fails, the temporary file is removed
// and voltex::Error naming `path` is thrown (a voltex::Error from the writer passes through
// unchanged).
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& writer);

// The same for content already in memory.
void write_file_atomically(const std::string& path, std::span<const uint8_t> bytes);

// Creates the folders above `path` that do not exist yet, for a file written into a new
// folder (a new golden image, a diff-image folder). Throws voltex::Error naming `path`.
void create_parent_folders(const std::string& path);

}  // namespace voltex
