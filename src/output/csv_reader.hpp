// Reading result files back (skymbd animate, skymbd plot): the header's column names and every
// row's numbers, an empty cell as NaN (a value the run left undetermined). readResult
// (result_reader.hpp) reads CSV or HDF5 into the same table.
#pragma once

#include <string>
#include <vector>

namespace skymbd::output {

struct ResultTable {
  std::string path;
  std::vector<std::string> names;            ///< the header's column names, in order
  std::vector<std::vector<double>> columns;  ///< columns[c][row]; NaN for an empty cell; empty when not read
  int row_count = 0;                         ///< the data rows (blank lines not counted)
  bool hdf5 = false;                         ///< read from an HDF5 file (no lines: rows are counted from 1)
  int rows() const { return row_count; }
  /// Where data row r (from 0) is, for a message: "file:LINE" (CSV) or "file: row N" (HDF5).
  std::string where(int r) const { return hdf5 ? path + ": row " + std::to_string(r + 1) : path + ":" + std::to_string(r + 2); }
  /// Where the column names are, for a message: "file:1" (CSV) or "file" (HDF5).
  std::string header() const { return hdf5 ? path : path + ":1"; }
  /// Index of the column called name, -1 when there is none.
  int find(const std::string& name) const;
  /// The column called name; throws std::invalid_argument "file:1: no column 'name' (...)" naming
  /// the columns with a name like it or, when none is, the first columns of the header.
  int require(const std::string& name) const;
};

struct ReadOptions {
  /// The columns whose cells are read as numbers (each must be in the header: ResultTable::require);
  /// empty: every column. The cells of the others are split off but not looked at.
  std::vector<std::string> columns;
  /// nan, inf and -inf cells as NaN (gaps, as empty cells) instead of errors.
  bool non_finite_as_gap = false;
  /// HDF5: read by a child process (fork), so that a damaged file on which the HDF5 library
  /// crashes is an error, not the end of this process (result_reader.hpp). false: read here.
  bool hdf5_in_child = true;
};

/// Reads a CSV result file: a header row (RFC 4180 quoting; a UTF-8 byte order mark and CRLF line
/// ends are taken), then rows of numbers, as many cells as the header. Throws std::invalid_argument
/// as "file:line: what is wrong", one line (a missing or empty file, a row of the wrong length, a
/// cell that is not a number; no data rows is not an error).
ResultTable readResultCsv(const std::string& path, const ReadOptions& options = {});

}  // namespace skymbd::output
