#include "output/matrix_market.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace skymbd::output {

void writeMatrixMarket(const std::string& path, const linalg::SkylineMatrix& a, const std::string& comment) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  std::size_t nnz = 0;
  for (int i = 0; i < a.size(); ++i)
    for (int j = a.firstCol(i); j <= i; ++j) nnz += a.at(i, j) != 0.0;
  std::fprintf(f, "%%%%MatrixMarket matrix coordinate real symmetric\n");
  if (!comment.empty()) std::fprintf(f, "%% %s\n", comment.c_str());
  std::fprintf(f, "%d %d %zu\n", a.size(), a.size(), nnz);
  for (int i = 0; i < a.size(); ++i)
    for (int j = a.firstCol(i); j <= i; ++j)
      if (a.at(i, j) != 0.0) std::fprintf(f, "%d %d %.17g\n", i + 1, j + 1, a.at(i, j));
  const bool bad = std::ferror(f) != 0;
  const bool closed = std::fclose(f) == 0;  // buffered output fails here on a full disk
  if (bad || !closed) throw std::runtime_error(path + ": write error: " + std::strerror(errno));
}

}  // namespace skymbd::output
