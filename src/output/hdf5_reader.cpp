#include "output/hdf5_support.hpp"
#include "output/result_reader.hpp"
#include "output/result_writer.hpp"

#include "model/text.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <new>
#include <stdexcept>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace skymbd::output {

namespace {

constexpr unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};

std::string show(const std::string& s) { return printable(s, 60, true); }

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument(path + ": " + what);
}

// a dataset of the result: its handle, shape and column names
struct Source {
  std::string name;
  h5::Handle id;
  int rank = 0;
  hsize_t rows = 0, cols = 1;
  std::vector<std::string> names;  // (2-D sets only)
};

bool openSource(const std::string& path, hid_t file, const char* name, bool required, Source& s) {
  s.name = name;
  // "dataset 'NAME'" (built piece by piece: "'" + std::string makes GCC 12 warn falsely of -Wrestrict)
  std::string ds = "dataset '";
  ds += name;
  ds += '\'';
  const htri_t has = H5Lexists(file, name, H5P_DEFAULT);
  if (has <= 0) {
    if (has < 0) fail(path, "cannot read the result file: " + h5::lastError());
    if (required)
      fail(path, std::string("not a result of skymbd run: no dataset '") + name + "' (skymbd run -o FILE.h5 writes t, q, qd, qdd)");
    return false;
  }
  s.id = h5::Handle(H5Dopen2(file, name, H5P_DEFAULT));
  if (!s.id) fail(path, ds + " cannot be read (not a dataset?): " + h5::lastError());
  h5::Handle space(H5Dget_space(s.id.get()));
  h5::Handle type(H5Dget_type(s.id.get()));
  if (!space || !type) fail(path, "cannot read " + ds + ": " + h5::lastError());
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) fail(path, ds + " does not hold numbers");
  s.rank = H5Sget_simple_extent_ndims(space.get());
  const int want = std::string(name) == "t" ? 1 : 2;
  if (s.rank != want)
    fail(path, ds + " has " + std::to_string(s.rank) + " dimensions, not " + std::to_string(want));
  hsize_t dims[2] = {0, 1};
  if (H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0) fail(path, "cannot read " + ds + ": " + h5::lastError());
  s.rows = dims[0];
  if (want == 2) {
    s.cols = dims[1];
    std::string why;
    if (!h5::readStringsAttribute(s.id.get(), "columns", s.names, why))
      fail(path, ds + ": no column names (" + why + ")");
    if (s.names.size() != s.cols)
      fail(path, ds + " has " + std::to_string(s.cols) + " columns but " +
                     std::to_string(s.names.size()) + " names in its attribute 'columns'");
    for (std::size_t c = 0; c < s.names.size(); ++c)
      if (s.names[c].empty()) fail(path, ds + ": column " + std::to_string(c + 1) + " has no name");
  }
  return true;
}

}  // namespace

bool hasHdf5Signature(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  bool found = false;
  unsigned char b[8];
  for (long at = 0; !found && at <= (1L << 20); at = at ? 2 * at : 512) {
    if (std::fseek(f, at, SEEK_SET) != 0 || std::fread(b, 1, 8, f) != 8) break;
    found = std::memcmp(b, kSignature, 8) == 0;
  }
  std::fclose(f);
  return found;
}

ResultTable readResult(const std::string& path, const ReadOptions& options) {
  if (hasHdf5Signature(path)) return readResultHdf5(path, options);
  if (!isHdf5Path(path)) return readResultCsv(path, options);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, "cannot read the result file: it is a directory");
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    fail(path, std::string("cannot read the result file: ") + std::strerror(errno));
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size == 0) fail(path, "the file is empty: not an HDF5 result (skymbd run -o FILE.h5 writes one)");
  fail(path, "not an HDF5 file (it does not start with the HDF5 signature: damaged, or not HDF5)");
}

namespace {

// the reading itself, in this process
ResultTable readHdf5Here(const std::string& path, const ReadOptions& options) {
  h5::quiet();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, "cannot read the result file: it is a directory");
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    fail(path, std::string("cannot read the result file: ") + std::strerror(errno));
  }
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
#if H5_VERSION_GE(1, 10, 7)
  // no lock: a result still being written (its writer holds a lock) is read as last flushed
  if (fapl) H5Pset_file_locking(fapl.get(), false, true);
#endif
  h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl ? fapl.get() : H5P_DEFAULT));
  if (!file) fail(path, "cannot read the result file: not a readable HDF5 file (" + h5::lastError() + ")");

  Source t, q, qd, qdd, extra, lambda;
  openSource(path, file.get(), "t", true, t);
  openSource(path, file.get(), "q", true, q);
  openSource(path, file.get(), "qd", true, qd);
  openSource(path, file.get(), "qdd", true, qdd);
  openSource(path, file.get(), "extra", false, extra);
  openSource(path, file.get(), "lambda", false, lambda);
  const bool spatial_shape = q.cols % 7 == 0 && qd.cols == q.cols / 7 * 6 && q.cols != qd.cols;
  if ((qd.cols != q.cols && !spatial_shape) || qdd.cols != qd.cols)
    fail(path, "datasets 'q', 'qd' and 'qdd' have " + std::to_string(q.cols) + ", " + std::to_string(qd.cols) + " and " +
                   std::to_string(qdd.cols) + " columns: not a result of skymbd run");
  std::vector<Source*> sources{&t, &q, &qd, &qdd};
  if (extra.id) sources.push_back(&extra);
  if (lambda.id) sources.push_back(&lambda);
  // the rows every dataset has (equal but for a writer stopped between two datasets' writes)
  hsize_t rows = t.rows;
  for (const Source* s : sources) rows = std::min(rows, s->rows);
  if (rows > static_cast<hsize_t>(INT_MAX)) fail(path, "too many rows (" + std::to_string(rows) + ")");

  ResultTable table;
  table.path = path;
  table.hdf5 = true;
  table.row_count = static_cast<int>(rows);
  // the columns in a CSV's order: t, per body x, y, phi, vx, vy, w, ax, ay, alpha (spatial: its
  // 19), the extra
  // columns; then lambda's. at[c]: (source, column in it)
  std::vector<std::pair<Source*, hsize_t>> at;
  const auto add = [&](Source* s, hsize_t c) {
    table.names.push_back(s == &t ? std::string("t") : s->names[c]);
    at.emplace_back(s, c);
  };
  add(&t, 0);
  const hsize_t nb3 = q.cols / 7;  // spatial: q 7 and qd, qdd 6 per body
  if (spatial_shape) {
    for (hsize_t b = 0; b < nb3; ++b) {
      for (hsize_t k = 0; k < 7; ++k) add(&q, 7 * b + k);
      for (Source* s : {&qd, &qdd})
        for (hsize_t k = 0; k < 6; ++k) add(s, 6 * b + k);
    }
  } else if (q.cols % 3 == 0) {
    for (hsize_t b = 0; b < q.cols; b += 3)
      for (Source* s : {&q, &qd, &qdd})
        for (hsize_t k = 0; k < 3; ++k) add(s, b + k);
  } else {
    for (Source* s : {&q, &qd, &qdd})
      for (hsize_t c = 0; c < s->cols; ++c) add(s, c);
  }
  for (Source* s : {&extra, &lambda})
    if (s->id)
      for (hsize_t c = 0; c < s->cols; ++c) add(s, c);

  std::vector<std::size_t> read;
  if (options.columns.empty()) {
    for (std::size_t c = 0; c < table.names.size(); ++c) read.push_back(c);
  } else {
    for (const std::string& n : options.columns) read.push_back(static_cast<std::size_t>(table.require(n)));
    std::sort(read.begin(), read.end());
    read.erase(std::unique(read.begin(), read.end()), read.end());
  }
  table.columns.assign(table.names.size(), {});
  for (const std::size_t c : read) table.columns[c].resize(static_cast<std::size_t>(rows));

  // each dataset asked for, in blocks of rows of at most 8 MiB
  std::vector<double> buf;
  for (Source* s : sources) {
    std::vector<std::size_t> mine;  // the table's columns read from s
    for (const std::size_t c : read)
      if (at[c].first == s) mine.push_back(c);
    if (mine.empty() || rows == 0) continue;
    const hsize_t block = std::max<hsize_t>(1, (8u << 20) / (8 * s->cols));
    h5::Handle space(H5Dget_space(s->id.get()));
    if (!space) fail(path, "cannot read dataset '" + s->name + "': " + h5::lastError());
    for (hsize_t r0 = 0; r0 < rows; r0 += block) {
      const hsize_t n = std::min(block, rows - r0);
      const hsize_t start[2] = {r0, 0}, count[2] = {n, s->cols};
      buf.resize(static_cast<std::size_t>(n * s->cols));
      h5::Handle mem(H5Screate_simple(s->rank, count, nullptr));
      if (!mem || H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0 ||
          H5Dread(s->id.get(), H5T_NATIVE_DOUBLE, mem.get(), space.get(), H5P_DEFAULT, buf.data()) < 0)
        fail(path, "cannot read dataset '" + s->name + "' (rows " + std::to_string(r0 + 1) + " to " +
                       std::to_string(r0 + n) + "): " + h5::lastError());
      for (const std::size_t c : mine) {
        const hsize_t col = at[c].second;
        std::vector<double>& out = table.columns[c];
        for (hsize_t i = 0; i < n; ++i) {
          double v = buf[static_cast<std::size_t>(i * s->cols + col)];
          if (std::isinf(v)) {
            if (!options.non_finite_as_gap)
              fail(path, "row " + std::to_string(r0 + i + 1) + ": column '" + show(table.names[c]) + "' is " +
                             (v > 0 ? "+infinite" : "-infinite") + ", not a finite number");
            v = std::numeric_limits<double>::quiet_NaN();
          }
          out[static_cast<std::size_t>(r0 + i)] = v;
        }
      }
    }
  }
  return table;
}


// ---- the reading in a child process --------------------------------------------------------
// The HDF5 library does not check all it reads: a damaged file can make it read out of bounds
// (a changed byte in a global heap collection, where the column names are) and crash. So the
// file is read by a child process (fork), which sends the table back through a pipe; its crash
// is this process's one-line error.

bool writeAll(int fd, const void* p, std::size_t n) {
  const char* c = static_cast<const char*>(p);
  while (n > 0) {
    const ssize_t w = ::write(fd, c, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    c += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool readAll(int fd, void* p, std::size_t n) {
  char* c = static_cast<char*>(p);
  while (n > 0) {
    const ssize_t r = ::read(fd, c, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    c += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

bool writeText(int fd, const std::string& s) {
  const std::uint64_t n = s.size();
  return writeAll(fd, &n, sizeof n) && writeAll(fd, s.data(), s.size());
}

// what the child sends: a status byte (0 the table, 1 an invalid_argument, 2 out of memory,
// 3 another error) and then the table (rows, names, the columns read and their values) or the message
[[noreturn]] void childRead(int fd, const std::string& path, const ReadOptions& options) {
  // a crash here must end the child quietly (no sanitizer report, no core): the parent says it
  for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(sig, SIG_DFL);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) ::dup2(null, 2);
  unsigned char status = 0;
  std::string message;
  try {
    const ResultTable t = readHdf5Here(path, options);
    bool ok = writeAll(fd, &status, 1);
    const std::uint64_t rows = static_cast<std::uint64_t>(t.row_count), names = t.names.size();
    ok = ok && writeAll(fd, &rows, sizeof rows) && writeAll(fd, &names, sizeof names);
    for (const std::string& n : t.names) ok = ok && writeText(fd, n);
    std::uint64_t read = 0;
    for (const auto& c : t.columns) read += c.empty() ? 0 : 1;
    ok = ok && writeAll(fd, &read, sizeof read);
    for (std::size_t c = 0; ok && c < t.columns.size(); ++c) {
      if (t.columns[c].empty()) continue;
      const std::uint64_t k = c;
      ok = writeAll(fd, &k, sizeof k) && writeAll(fd, t.columns[c].data(), t.columns[c].size() * sizeof(double));
    }
    ::_exit(ok ? 0 : 4);
  } catch (const std::invalid_argument& e) {
    status = 1;
    message = e.what();
  } catch (const std::bad_alloc&) {
    status = 2;
  } catch (const std::exception& e) {
    status = 3;
    message = e.what();
  } catch (...) {
    status = 3;
  }
  const bool ok = writeAll(fd, &status, 1) && writeText(fd, message);
  ::_exit(ok ? 0 : 4);
}

// the child reaped, however the parent leaves
struct Child {
  pid_t pid = -1;
  int status = 0;
  bool reaped = false;
  int wait() {
    while (!reaped && ::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    reaped = true;
    return status;
  }
  ~Child() {
    if (pid > 0 && !reaped) {
      ::kill(pid, SIGKILL);
      wait();
    }
  }
};

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

ResultTable readResultHdf5(const std::string& path, const ReadOptions& options) {
  if (!options.hdf5_in_child) return readHdf5Here(path, options);
  std::error_code ec;  // the plain reasons first, without a child
  if (std::filesystem::is_directory(path, ec)) fail(path, "cannot read the result file: it is a directory");
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    fail(path, std::string("cannot read the result file: ") + std::strerror(errno));
  }
  int fds[2];
  if (::pipe(fds) != 0) return readHdf5Here(path, options);  // (no pipe: read here)
  Fd in{fds[0]}, out{fds[1]};
  std::fflush(nullptr);  // (nothing buffered is written twice)
  Child child;
  child.pid = ::fork();
  if (child.pid < 0) return readHdf5Here(path, options);  // (no process: read here)
  if (child.pid == 0) {
    ::close(fds[0]);
    childRead(fds[1], path, options);
  }
  ::close(out.fd);
  out.fd = -1;
  const auto broken = [&]() -> std::string {
    const int st = child.wait();
    if (WIFSIGNALED(st))
      return "cannot read the result file: the HDF5 library failed on it (signal " + std::to_string(WTERMSIG(st)) +
             "): the file is damaged";
    return "cannot read the result file: its reading stopped part way (exit status " +
           std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) + "): the file is damaged";
  };
  unsigned char status = 0;
  if (!readAll(in.fd, &status, 1)) fail(path, broken());
  if (status != 0) {
    std::uint64_t n = 0;
    std::string message;
    if (readAll(in.fd, &n, sizeof n) && n < (1u << 20)) {
      message.resize(static_cast<std::size_t>(n));
      if (!readAll(in.fd, message.data(), message.size())) message.clear();
    }
    child.wait();
    if (status == 2) throw std::bad_alloc();
    if (status == 1) throw std::invalid_argument(message.empty() ? path + ": cannot read the result file" : message);
    fail(path, "cannot read the result file: " + (message.empty() ? std::string("an error") : message));
  }
  ResultTable t;
  t.path = path;
  t.hdf5 = true;
  std::uint64_t rows = 0, names = 0, read = 0;
  if (!readAll(in.fd, &rows, sizeof rows) || !readAll(in.fd, &names, sizeof names) || rows > INT_MAX ||
      names > (std::uint64_t(1) << 28))
    fail(path, broken());
  t.row_count = static_cast<int>(rows);
  t.names.resize(static_cast<std::size_t>(names));
  for (std::string& n : t.names) {
    std::uint64_t len = 0;
    if (!readAll(in.fd, &len, sizeof len) || len > (1u << 20)) fail(path, broken());
    n.resize(static_cast<std::size_t>(len));
    if (!readAll(in.fd, n.data(), n.size())) fail(path, broken());
  }
  t.columns.assign(t.names.size(), {});
  if (!readAll(in.fd, &read, sizeof read) || read > names) fail(path, broken());
  for (std::uint64_t k = 0; k < read; ++k) {
    std::uint64_t c = 0;
    if (!readAll(in.fd, &c, sizeof c) || c >= names) fail(path, broken());
    std::vector<double>& col = t.columns[static_cast<std::size_t>(c)];
    col.resize(static_cast<std::size_t>(rows));
    if (!readAll(in.fd, col.data(), col.size() * sizeof(double))) fail(path, broken());
  }
  const int st = child.wait();
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) fail(path, broken());
  return t;
}

}  // namespace skymbd::output
