#include "output/png.hpp"

#include "output/files.hpp"

#include <png.h>

#include <cstring>
#include <stdexcept>

namespace skymbd::output {

namespace {

// png_image keeps its error text in message; png_image_free releases what a failed call held
struct PngImage {
  png_image img;
  PngImage() {
    std::memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
  }
  ~PngImage() { png_image_free(&img); }
  PngImage(const PngImage&) = delete;
  PngImage& operator=(const PngImage&) = delete;
  std::string message() const { return img.message[0] != '\0' ? std::string(img.message) : std::string("libpng error"); }
};

}  // namespace

void writePng(const std::string& path, const Image& img) {
  if (img.width <= 0 || img.height <= 0)
    throw std::runtime_error(path + ": cannot write an empty image (" + std::to_string(img.width) + " x " +
                             std::to_string(img.height) + " pixels)");
  const std::size_t stride = 3 * static_cast<std::size_t>(img.width);
  if (img.rgb.size() != stride * static_cast<std::size_t>(img.height))
    throw std::runtime_error(path + ": image data of " + std::to_string(img.rgb.size()) + " bytes for " +
                             std::to_string(img.width) + " x " + std::to_string(img.height) + " RGB pixels");
  PngImage p;
  p.img.width = static_cast<png_uint_32>(img.width);
  p.img.height = static_cast<png_uint_32>(img.height);
  p.img.format = PNG_FORMAT_RGB;
  // encoded in memory, then written whole (png_image_write_to_file removes a file it could not
  // finish: as root, /dev/full itself)
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&p.img, nullptr, &size, 0, img.rgb.data(), static_cast<png_int_32>(stride), nullptr))
    throw std::runtime_error(path + ": cannot write the PNG file: " + p.message());
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&p.img, bytes.data(), &size, 0, img.rgb.data(), static_cast<png_int_32>(stride), nullptr))
    throw std::runtime_error(path + ": cannot write the PNG file: " + p.message());
  bytes.resize(size);
  writeFileWhole(path, bytes, "the PNG file");
}

Image readPng(const std::string& path) {
  PngImage p;
  if (!png_image_begin_read_from_file(&p.img, path.c_str()))
    throw std::runtime_error(path + ": cannot read the PNG file: " + p.message());
  p.img.format = PNG_FORMAT_RGB;
  if (static_cast<unsigned long long>(p.img.width) * p.img.height > (1ull << 28))
    throw std::runtime_error(path + ": PNG of " + std::to_string(p.img.width) + " x " + std::to_string(p.img.height) +
                             " pixels, too large to read");
  Image out;
  out.width = static_cast<int>(p.img.width);
  out.height = static_cast<int>(p.img.height);
  out.rgb.resize(PNG_IMAGE_SIZE(p.img));
  const png_color white{255, 255, 255};
  if (!png_image_finish_read(&p.img, &white, out.rgb.data(), 0, nullptr))
    throw std::runtime_error(path + ": cannot read the PNG file: " + p.message());
  return out;
}

}  // namespace skymbd::output
