// PNG files through libpng (its simplified API of 1.6): 8-bit RGB images written and read, for
// `skymbd pattern` and the tests that check the pictures of `skymbd pattern` and `skymbd plot`.
#pragma once

#include <string>
#include <vector>

namespace skymbd::output {

/// An 8-bit RGB image, rows top to bottom, 3 bytes per pixel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> rgb;  // (3 width height)
};

/// Writes img as an 8-bit RGB PNG file. Throws std::runtime_error, one line naming the file, when
/// the image is malformed (no pixels, rgb not 3 width height bytes) or the file cannot be written
/// (no file is left behind then).
void writePng(const std::string& path, const Image& img);

/// Reads any PNG file (grey, palette, 16-bit, with alpha: composed over white) as 8-bit RGB.
/// Throws std::runtime_error, one line naming the file, when it cannot be read or is not a PNG.
Image readPng(const std::string& path);

}  // namespace skymbd::output
