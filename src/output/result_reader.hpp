// Reading a result file back, CSV or HDF5, into one ResultTable (csv_reader.hpp): what skymbd
// plot and skymbd animate read. An HDF5 result (docs/output.md) gives the columns a CSV of the
// same run has, in the same order (t; per body x, y, phi, vx, vy, w, ax, ay, alpha; the extra
// columns), then its Lagrange multipliers (lambda's columns); a NaN is an empty cell.
#pragma once

#include "output/csv_reader.hpp"

#include <string>

namespace skymbd::output {

/// Reads path as HDF5 when it starts with the HDF5 signature (at byte 0, or 512, 1024, ... as
/// after a user block), else as CSV (readResultCsv); a file named .h5 or .hdf5 without the
/// signature is an error. Throws std::invalid_argument, one line naming the file.
ResultTable readResult(const std::string& path, const ReadOptions& options = {});

/// Reads an HDF5 result file (datasets t, q, qd, qdd, and extra and lambda where present, each
/// 2-D one with its attribute columns). Throws std::invalid_argument "file: what is wrong", one
/// line (not HDF5 or damaged, a dataset missing or of the wrong shape, a value that cannot be
/// read; +-inf where options.non_finite_as_gap is false). The file is read by a child process
/// (fork; options.hdf5_in_child) which sends the table back through a pipe: the HDF5 library
/// does not check all it reads, and a damaged file can make it crash; that is then this error,
/// "file: cannot read the result file: the HDF5 library failed on it (signal N): the file is damaged".
ResultTable readResultHdf5(const std::string& path, const ReadOptions& options = {});

/// True when the file at path starts with the HDF5 signature (false when it cannot be read).
bool hasHdf5Signature(const std::string& path);

}  // namespace skymbd::output
