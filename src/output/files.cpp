#include "output/files.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace skymbd::output {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& path, const std::string& what, const std::string& why) {
  throw std::runtime_error(path + ": cannot write " + what + ": " + why);
}

// path exists and is not a regular file (a device, a pipe, a socket)
bool special(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  return !ec && fs::exists(st) && !fs::is_regular_file(st);
}

void writeDirect(const std::string& path, std::string_view bytes, const std::string& what) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) fail(path, what, std::strerror(errno));
  const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() && std::fflush(f) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !wrote) fail(path, what, std::strerror(wrote ? errno : err));
}

}  // namespace

void writeFileWhole(const std::string& path, std::string_view bytes, const std::string& what) {
  if (special(path)) return writeDirect(path, bytes, what);
  const std::string part = path + ".part";
  try {
    writeDirect(part, bytes, what);
  } catch (const std::runtime_error& e) {
    std::remove(part.c_str());
    const std::string w = e.what();  // the reason, said against the file asked for
    fail(path, what, w.substr(w.rfind(": ") + 2));
  }
  moveIntoPlace(part, path, what);
}

void moveIntoPlace(const std::string& tmp, const std::string& path, const std::string& what) {
  if (special(path)) {
    std::ifstream in(tmp, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::remove(tmp.c_str());
    return writeDirect(path, bytes, what);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    fail(path, what, ec.message());
  }
}

}  // namespace skymbd::output
