// Reading result files back (skymbd animate, skymbd plot): the header's column names and every
// row's numbers, an empty cell as NaN (a value the run left undetermined).
#pragma once

#include <string>
#include <vector>

namespace skymbd::output {

struct ResultTable {
  std::string path;
  std::vector<std::string> names;            ///< the header's column names, in order
  std::vector<std::vector<double>> columns;  ///< columns[c][row]; NaN for an empty cell; empty when not read
  int row_count = 0;                         ///< the data rows (blank lines not counted)
  int rows() const { return row_count; }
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
};

/// Reads a CSV result file: a header row (RFC 4180 quoting; a UTF-8 byte order mark and CRLF line
/// ends are taken), then rows of numbers, as many cells as the header. Throws std::invalid_argument
/// as "file:line: what is wrong", one line (a missing or empty file, a row of the wrong length, a
/// cell that is not a number; no data rows is not an error).
ResultTable readResultCsv(const std::string& path, const ReadOptions& options = {});

}  // namespace skymbd::output
