// Matrix Market output of a symmetric skyline matrix (coordinate real symmetric, lower part).
#pragma once

#include "linalg/skyline.hpp"

#include <string>

namespace skymbd::output {

/// Writes the entries inside the envelope that are nonzero. Throws std::runtime_error on I/O failure.
void writeMatrixMarket(const std::string& path, const linalg::SkylineMatrix& a, const std::string& comment = {});

}  // namespace skymbd::output
