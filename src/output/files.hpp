// Writing an output file whole. A regular file (or a new one) is written to a temporary file
// beside it and renamed into place, so a failure leaves the old file or none, never half a file.
// Anything else (a device such as /dev/stdout or /dev/full, a pipe) is written to directly:
// renaming over it would replace the device with a file, and removing it after a failed write
// (as libpng's png_image_write_to_file does) would delete the device.
#pragma once

#include <string>
#include <string_view>

namespace skymbd::output {

/// Writes bytes to path; throws std::runtime_error "path: cannot write <what>: reason".
void writeFileWhole(const std::string& path, std::string_view bytes, const std::string& what);

/// A new empty file to write path's contents into by name (a library that opens the file
/// itself, HDF5), then moved there by moveIntoPlace: beside path, with the mode path has or a
/// new file's; in the temporary directory when path is not a regular file. Throws as writeFileWhole.
std::string temporaryFor(const std::string& path, const std::string& what);

/// Moves the finished file tmp (beside path) to path the same way: renamed over a regular file,
/// copied into anything else (and tmp removed). Throws std::runtime_error as writeFileWhole.
void moveIntoPlace(const std::string& tmp, const std::string& path, const std::string& what);

}  // namespace skymbd::output
