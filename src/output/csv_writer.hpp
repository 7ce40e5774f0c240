// Result files: one CSV row per report time with t and, per body in model order (or the bodies
// chosen: ResultLayout::bodies), x, y, phi, vx, vy, w, ax, ay, alpha (centre of mass, global
// axes, phi not wrapped; spatial models: the 19 columns of bodyQuantities), then the extra columns. Numbers as %.17g (by
// std::to_chars, the same text in a third of snprintf's time): read back, every double is the one written.
#pragma once

#include "model/model.hpp"
#include "output/result_writer.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace skymbd::output {

class CsvWriter final : public ResultWriter {
 public:
  /// Opens path and writes the header (the bodies' columns, then extra_columns); throws
  /// std::runtime_error when it cannot. bodies: the bodies written (indices, model order; empty: all).
  CsvWriter(const std::string& path, const Model& model, const std::vector<std::string>& extra_columns = {},
            const std::vector<int>& bodies = {});
  ~CsvWriter() override;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Writes one row and flushes it, so a failing run keeps every row written before.
  /// Throws std::runtime_error when the file cannot take it (a full disk).
  /// extra: one value per extra column (may be nullptr when there are none).
  void row(double t, const double* q, const double* qd, const double* qdd, const double* extra = nullptr);
  /// As above (the CSV has no lambda columns: lambda is not looked at).
  void row(double t, const double* q, const double* qd, const double* qdd, const double* extra,
           const double* lambda) override;
  int rows() const override { return rows_; }
  /// Extra columns to leave empty in every row from now on (a value that is not determined,
  /// e.g. the reactions of a joint with rows removed as redundant): one flag per extra column.
  void setBlankColumns(std::vector<bool> blank) override;
  /// Closes the file (every row has been flushed already).
  void finish(const std::string& status) override;
  const char* format() const override { return "CSV"; }

 private:
  std::FILE* f_ = nullptr;
  const Model* model_;           // given to the constructor: it must outlive the writer
  std::vector<int> bodies_;
  std::vector<double> values_;   // one body's columns (spatial rows)
  int nextra_ = 0;
  int rows_ = 0;
  std::string path_;
  std::vector<bool> blank_;
  // a row is formatted here and handed to the FILE in pieces of at most kChunk characters
  static constexpr std::size_t kChunk = 1 << 16;
  std::vector<char> buf_;
  std::size_t len_ = 0;
  void put(double v);            // ",v" (%.17g)
  void drain();                  // buf_[0, len_) to the file
};

/// The CSV header for a model (and extra columns after the bodies'); bodies: the bodies written
/// (empty: all).
std::string csvHeader(const Model& model, const std::vector<std::string>& extra_columns = {},
                      const std::vector<int>& bodies = {});

}  // namespace skymbd::output
