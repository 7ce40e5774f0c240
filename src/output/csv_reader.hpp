// Reading result files back (skymbd animate, skymbd plot): the header's column names and every
// row's numbers, an empty cell as NaN (a value the run left undetermined).
#pragma once

#include <string>
#include <vector>

namespace skymbd::output {

struct ResultTable {
  std::string path;
  std::vector<std::string> names;            ///< the header's column names, in order
  std::vector<std::vector<double>> columns;  ///< columns[c][row]; NaN for an empty cell
  int rows() const { return columns.empty() ? 0 : static_cast<int>(columns[0].size()); }
  /// Index of the column called name, -1 when there is none.
  int find(const std::string& name) const;
  /// The column called name; throws std::invalid_argument naming the file and, when there are,
  /// the columns with a name like it.
  int require(const std::string& name) const;
};

/// Reads a CSV result file: a header row (RFC 4180 quoting), then rows of numbers, as many cells
/// as the header. Throws std::invalid_argument as "file:line: what is wrong" (a missing or empty
/// file, a row of the wrong length, a cell that is not a number; no data rows is not an error).
ResultTable readResultCsv(const std::string& path);

}  // namespace skymbd::output
