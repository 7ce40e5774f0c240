// Result files: one CSV row per report time with t and, per body in model order,
// x, y, phi, vx, vy, w, ax, ay, alpha (centre of mass, global axes, phi not wrapped).
#pragma once

#include "model/model.hpp"

#include <cstdio>
#include <string>

namespace skymbd::output {

class CsvWriter {
 public:
  /// Opens path and writes the header; throws std::runtime_error when it cannot.
  CsvWriter(const std::string& path, const Model& model);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Writes one row and flushes it, so a failing run keeps every row written before.
  /// Throws std::runtime_error when the file cannot take it (a full disk).
  void row(double t, const double* q, const double* qd, const double* qdd);
  int rows() const { return rows_; }

 private:
  std::FILE* f_ = nullptr;
  int nb_ = 0;
  int rows_ = 0;
  std::string path_;
};

/// The CSV header for a model.
std::string csvHeader(const Model& model);

}  // namespace skymbd::output
