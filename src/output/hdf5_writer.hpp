// HDF5 result files (`skymbd run -o out.h5`; docs/output.md): datasets t (n), q, qd, qdd
// (n x 3 nb: x, y, phi / vx, vy, w / ax, ay, alpha per body written), lambda (n x nc, when the
// rows carry it) and extra (n x the extra columns: reactions, energies), each with the
// attributes columns and units; the file's attributes name the model, the bodies and the run's
// status. Every dataset is extendible along time, chunked (about 256 KiB a chunk) and
// compressed (shuffle + deflate). Rows are gathered in memory, a chunk at a time, and written
// when a chunk is full, at least once a second (then the file is flushed), and at the end of the
// run, whatever its end: a failed or interrupted run leaves a valid file with every row reported.
#pragma once

#include "output/result_writer.hpp"

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace skymbd::output {

class Hdf5Writer final : public ResultWriter {
 public:
  /// Creates path (replacing a file there) with the layout's datasets and attributes; throws
  /// std::runtime_error "path: cannot write the result file: reason".
  Hdf5Writer(const std::string& path, const Model& model, const ResultLayout& layout);
  ~Hdf5Writer() override;
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  void row(double t, const double* q, const double* qd, const double* qdd, const double* extra,
           const double* lambda) override;
  int rows() const override { return rows_; }
  void setBlankColumns(std::vector<bool> blank) override;
  void finish(const std::string& status) override;
  const char* format() const override { return "HDF5"; }

  /// Writes the rows gathered so far and flushes the file (done by itself at least once a second).
  void flush();

  /// The chunk's rows of a dataset of that many columns (about kChunkBytes a chunk, 1 to 4096 rows).
  static int chunkRows(int columns);
  static constexpr std::size_t kChunkBytes = 256 * 1024;
  /// The deflate level (1 fastest .. 9 smallest).
  static constexpr unsigned kDeflateLevel = 4;

 private:
  struct Set {
    std::int64_t id = -1;     // hid_t of the dataset
    int columns = 0;          // 0 for t (one dimension)
    std::vector<double> buf;  // the rows gathered, row-major
  };
  void writeGathered();
  void close() noexcept;
  [[noreturn]] void fail(const std::string& what) const;

  std::string path_;
  std::int64_t file_ = -1;
  std::vector<int> bodies_;
  const Model* model_ = nullptr;  // spatial models (they must outlive the writer), else nullptr
  std::vector<double> values_;     // one spatial body's columns
  Set t_, q_, qd_, qdd_, extra_, lambda_;
  std::vector<bool> blank_, lambda_blank_;
  int nextra_ = 0, nlambda_ = 0;
  int rows_ = 0;            // rows given
  std::int64_t written_ = 0;  // rows in the datasets
  int gathered_ = 0;        // rows in the buffers
  int capacity_ = 1;        // rows a buffer holds
  std::chrono::steady_clock::time_point last_flush_;
  bool finished_ = false;
};

}  // namespace skymbd::output
