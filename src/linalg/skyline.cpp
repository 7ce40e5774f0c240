#include "linalg/skyline.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skymbd::linalg {

std::string FactorStatus::message() const {
  std::ostringstream os;
  switch (code) {
    case Code::ok: return "ok";
    case Code::zero_pivot: os << "zero pivot"; break;
    case Code::not_positive: os << "negative pivot (matrix not positive definite)"; break;
    case Code::not_finite: return "a pivot that is not finite at row " + std::to_string(pivot);
  }
  os << " at row " << pivot << " (d = " << value << ")";
  return os.str();
}

SkylineMatrix::SkylineMatrix(const std::vector<int>& first_col)
    : n_(static_cast<int>(first_col.size())), first_(first_col), diag_(first_col.size()) {
  std::size_t p = 0;
  for (int i = 0; i < n_; ++i) {
    if (first_[i] < 0 || first_[i] > i) throw std::invalid_argument("SkylineMatrix: first column out of range");
    p += static_cast<std::size_t>(i - first_[i]);
    diag_[i] = p;
    ++p;
  }
  values_.assign(p, 0.0);
}

int SkylineMatrix::bandwidth() const {
  int b = 0;
  for (int i = 0; i < n_; ++i) b = std::max(b, i - first_[i]);
  return b;
}

void SkylineMatrix::setZero() {
  std::fill(values_.begin(), values_.end(), 0.0);
  factorized_ = false;
}

FactorStatus SkylineMatrix::factorize(double pivot_tol) { return factor<false>(pivot_tol, nullptr, nullptr); }

FactorStatus SkylineMatrix::factorizeDroppingDependent(double tol, std::vector<int>& dropped,
                                                       std::vector<std::vector<double>>& dropped_multipliers) {
  dropped.clear();
  dropped_multipliers.clear();
  return factor<true>(tol, &dropped, &dropped_multipliers);
}

template <bool Drop>
FactorStatus SkylineMatrix::factor(double pivot_tol, std::vector<int>* dropped,
                                   std::vector<std::vector<double>>* multipliers) {
  double* a = values_.data();
  std::vector<unsigned char> gone;  // Drop: rows dropped so far
  if constexpr (Drop) gone.assign(static_cast<std::size_t>(n_), 0);
  // the smallest ratio d / A(i,i) so far, kept as m = min d / zero with zero = pivot_tol |A(i,i)|
  // (already at hand): a multiply and a compare per row, a division only when it falls
  double m = 1.0 / pivot_tol;
  int min_row = -1;
  for (int i = 0; i < n_; ++i) {
    const int fi = first_[i];
    double* row_i = a + diag_[i] - (i - fi);  // row_i[k - fi] = A(i, k)
    // g(i,j) = A(i,j) - sum_{k<j} g(i,k) L(j,k), where g(i,k) = L(i,k) D(k) (rows j < i are final)
    for (int j = fi + 1; j < i; ++j) {
      const int fj = first_[j];
      const int k0 = std::max(fi, fj);
      const double* row_j = a + diag_[j] - (j - fj);
      double s = 0.0;
      for (int k = k0; k < j; ++k) s += row_i[k - fi] * row_j[k - fj];
      row_i[j - fi] -= s;
    }
    // L(i,j) = g(i,j) / D(j); D(i) = A(i,i) - sum_j g(i,j) L(i,j)
    double d = row_i[i - fi];
    const bool zero_diagonal = d == 0.0;
    // zero relative to the row's own diagonal, so that scale elsewhere does not matter
    const double zero = pivot_tol * (d != 0.0 ? std::abs(d) : 1.0);
    for (int j = fi; j < i; ++j) {
      const double g = row_i[j - fi];
      double l = g / a[diag_[j]];
      if constexpr (Drop) {
        if (gone[j]) l = 0.0;  // a dropped row takes no part
      }
      row_i[j - fi] = l;
      d -= g * l;
    }
    if (!std::isfinite(d)) return {FactorStatus::Code::not_finite, i, d, m * pivot_tol, min_row};
    if constexpr (Drop) {
      if (zero_diagonal || std::abs(d) <= zero) {
        dropped->push_back(i);
        multipliers->emplace_back(row_i, row_i + (i - fi));
        std::fill(row_i, row_i + (i - fi), 0.0);
        row_i[i - fi] = 1.0;
        gone[i] = 1;
        continue;
      }
    } else {
      if (std::abs(d) <= zero) return {FactorStatus::Code::zero_pivot, i, d, 0.0, i};
    }
    if (d < 0.0) return {FactorStatus::Code::not_positive, i, d, m * pivot_tol, min_row};
    // d / zero < m without a division (zero > 0)
    if (d < m * zero) {
      m = d / zero;
      min_row = i;
    }
    row_i[i - fi] = d;
  }
  factorized_ = true;
  FactorStatus st;
  st.min_ratio = m * pivot_tol;
  st.min_row = min_row;
  return st;
}

template FactorStatus SkylineMatrix::factor<false>(double, std::vector<int>*, std::vector<std::vector<double>>*);
template FactorStatus SkylineMatrix::factor<true>(double, std::vector<int>*, std::vector<std::vector<double>>*);

void SkylineMatrix::dependency(int i, const std::vector<double>& multipliers, std::vector<double>& c) const {
  c.assign(static_cast<std::size_t>(n_), 0.0);
  const int fi = first_[i];
  for (int k = fi; k < i; ++k) c[k] = multipliers[k - fi];
  // x = L^-T c over the rows before i (rows from i on hold zero and stay so)
  const double* a = values_.data();
  for (int r = i - 1; r > 0; --r) {
    const int fr = first_[r];
    const double* row_r = a + diag_[r] - (r - fr);
    const double xr = c[r];
    if (xr == 0.0) continue;
    for (int k = fr; k < r; ++k) c[k] -= row_r[k - fr] * xr;
  }
}

void SkylineMatrix::solveInPlace(double* b) const {
  forwardSolve(b);
  diagonalSolve(b);
  backwardSolve(b);
}

void SkylineMatrix::forwardSolve(double* b, int from, bool tail_only) const {
  const double* a = values_.data();
  // row by row: dot product with the stored row
  for (int i = from; i < n_; ++i) {
    const int fi = first_[i];
    const int k0 = tail_only ? std::max(fi, from) : fi;
    const double* row_i = a + diag_[i] - (i - fi);
    double s = 0.0;
    for (int k = k0; k < i; ++k) s += row_i[k - fi] * b[k];
    b[i] -= s;
  }
}

void SkylineMatrix::diagonalSolve(double* b, int from) const {
  const double* a = values_.data();
  for (int i = from; i < n_; ++i) b[i] /= a[diag_[i]];
}

void SkylineMatrix::backwardSolve(double* b, int from) const {
  const double* a = values_.data();
  // column sweep over the stored rows, from the last row up
  for (int i = n_ - 1; i > from; --i) {
    const int fi = first_[i];
    const int k0 = std::max(fi, from);
    const double* row_i = a + diag_[i] - (i - fi);
    const double xi = b[i];
    for (int k = k0; k < i; ++k) b[k] -= row_i[k - fi] * xi;
  }
}

void SkylineMatrix::multiply(const double* x, double* y) const {
  const double* a = values_.data();
  for (int i = 0; i < n_; ++i) y[i] = 0.0;
  for (int i = 0; i < n_; ++i) {
    const int fi = first_[i];
    const double* row_i = a + diag_[i] - (i - fi);
    double s = 0.0;
    for (int k = fi; k < i; ++k) {
      s += row_i[k - fi] * x[k];
      y[k] += row_i[k - fi] * x[i];
    }
    y[i] += s + row_i[i - fi] * x[i];
  }
}

}  // namespace skymbd::linalg
