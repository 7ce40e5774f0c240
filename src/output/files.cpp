#include "output/files.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include <sys/stat.h>
#include <unistd.h>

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

// a temporary file of its own, base.part-XXXXXX (mkstemp: never an existing file or a link
// followed), with the mode path has, or a new file's: its descriptor, tmpl its name
int openTemporary(const std::string& base, const std::string& path, const std::string& what, std::string& tmpl) {
  tmpl = base + ".part-XXXXXX";
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) fail(path, what, std::strerror(errno));
  struct stat old {};
  mode_t mode = 0;
  if (::stat(path.c_str(), &old) == 0) {
    mode = old.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  ::fchmod(fd, mode);
  return fd;
}

}  // namespace

void writeFileWhole(const std::string& path, std::string_view bytes, const std::string& what) {
  if (special(path)) return writeDirect(path, bytes, what);
  std::string tmpl;
  const int fd = openTemporary(path, path, what, tmpl);  // beside path: the rename into place is atomic
  std::FILE* f = ::fdopen(fd, "wb");
  if (!f) {
    const int err = errno;
    ::close(fd);
    std::remove(tmpl.c_str());
    fail(path, what, std::strerror(err));
  }
  const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() && std::fflush(f) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !wrote) {
    const int why = wrote ? errno : err;
    std::remove(tmpl.c_str());
    fail(path, what, std::strerror(why));
  }
  moveIntoPlace(tmpl, path, what);
}

std::string temporaryFor(const std::string& path, const std::string& what) {
  std::string tmpl;
  const std::string base = special(path) ? (fs::temp_directory_path() / "skymbd").string() : path;
  ::close(openTemporary(base, path, what, tmpl));
  return tmpl;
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
