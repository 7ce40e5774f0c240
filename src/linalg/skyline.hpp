// Skyline (profile, envelope) storage of a symmetric matrix and its LDL^T factorisation.
//
// The lower triangle of row i is stored from its first nonzero column first(i) to the diagonal,
// contiguously, in one 1-D profile array; diag_[i] is the position of A(i,i) in that array
// (Fig. 3 of the method: "1-dimension profile array" plus "diagonal term location array").
// The envelope is fixed at construction; factorize() overwrites the values in place with L and D.
// This module depends on nothing but the standard library.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace skymbd::linalg {

/// Outcome of a factorisation: ok, or the first pivot (0-based row) that failed.
struct FactorStatus {
  enum class Code { ok, zero_pivot, not_positive, not_finite };
  Code code = Code::ok;
  int pivot = -1;        ///< row of the failed pivot, -1 when ok
  double value = 0.0;    ///< the failed pivot's value
  /// Smallest pivot relative to its row's diagonal, d_i / A(i,i), over the rows factorised, and
  /// its row: for a Gram matrix such as C it is sin^2 of the angle between that constraint row
  /// and the span of the rows before it, so it says how close the matrix is to singular.
  double min_ratio = 1.0;
  int min_row = -1;
  bool ok() const { return code == Code::ok; }
  std::string message() const;
};

/// Symmetric matrix in skyline storage; after factorize() it holds L (unit lower) and D.
class SkylineMatrix {
 public:
  SkylineMatrix() = default;
  /// first_col[i] <= i is the first stored column of row i.
  explicit SkylineMatrix(const std::vector<int>& first_col);

  int size() const { return n_; }
  /// Number of stored entries (the profile, diagonal included).
  std::size_t profile() const { return values_.size(); }
  /// Largest i - first(i) over the rows.
  int bandwidth() const;
  int firstCol(int i) const { return first_[i]; }
  const std::vector<int>& firstCols() const { return first_; }
  const std::vector<std::size_t>& diagPositions() const { return diag_; }

  /// True when (i, j), i >= j, lies inside the envelope.
  bool inEnvelope(int i, int j) const { return j >= first_[i] && j <= i; }
  /// Position of A(i, j), i >= j, inside the profile array (must be in the envelope).
  std::size_t pos(int i, int j) const { return diag_[i] - static_cast<std::size_t>(i - j); }
  double& at(int i, int j) { return values_[pos(i, j)]; }
  double at(int i, int j) const { return values_[pos(i, j)]; }
  double* data() { return values_.data(); }
  const double* data() const { return values_.data(); }
  void setZero();

  /// In-place LDL^T. pivot_tol (> 0): a pivot with |d_i| <= pivot_tol * |A(i,i)| is zero.
  /// Allocates nothing. Consecutive rows with the same first column (a joint's rows) are
  /// factorised together, so when a pivot fails, the rows after it that share its first column
  /// (at most five) may hold partial results; the rows before it hold their factors.
  /// The solves use the 1 / D_i this stores next to the matrix: after writing new values into
  /// the envelope, factorise again before solving.
  FactorStatus factorize(double pivot_tol = 1e-13);
  /// factorize(), and the forward sweep L z = b of a solve with it, in place (b becomes z), each
  /// group of rows right after it is factorised: the same factors and the same z as factorize()
  /// then forwardSolve(b), in one pass (the sweep's chain of dependent operations runs beside
  /// the factorisation's). Then diagonalSolve(b) and backwardSolve(b) finish the solve. When a
  /// pivot fails, b is partly swept.
  FactorStatus factorizeForward(double* b, double pivot_tol = 1e-13);
  /// LDL^T that drops dependent rows, for a positive semidefinite (Gram) matrix (tol > 0): a row whose
  /// pivot is |d_i| <= tol * A(i,i) (or whose diagonal is 0) is linearly dependent on the rows
  /// before it; it is listed in dropped (ascending) and factorised as an identity row (L row 0,
  /// D = 1, and L(k, i) = 0 below it), so the rest factorises as if it were absent. The
  /// multipliers L(i, first(i)..i-1) it had are kept in dropped_multipliers (one vector per
  /// dropped row): dependency() recovers the combination of earlier rows it equals.
  /// Returns not_finite or not_positive (d_i < -tol A(i,i)) as factorize() does.
  FactorStatus factorizeDroppingDependent(double tol, std::vector<int>& dropped,
                                          std::vector<std::vector<double>>& dropped_multipliers);
  /// After factorizeDroppingDependent: c with row i = sum_k c_k row k (k < i) in the Gram
  /// sense, from the multipliers of dropped row i (c = L^-T l over the rows before i). c: (n).
  void dependency(int i, const std::vector<double>& multipliers, std::vector<double>& c) const;
  /// Solves A x = b in place (b becomes x) using the factors: forward, diagonal, backward.
  /// Allocates nothing.
  void solveInPlace(double* b) const;

  // The three sweeps of solveInPlace on the rows [from, n) only, for right-hand sides that
  // change on a trailing block of rows (the partitioned solver's interface). b is indexed by
  // full row number throughout.
  /// L z = b on rows [from, n): b_i -= sum_k L_ik b_k over the row's envelope, where the b_k
  /// with k < from are read as already solved; tail_only: they are taken as zero (not read).
  void forwardSolve(double* b, int from = 0, bool tail_only = false) const;
  /// z_i /= D_i on rows [from, n) (a multiply by the 1 / D_i stored by the factorisation).
  void diagonalSolve(double* b, int from = 0) const;
  /// L^T x = z restricted to rows [from, n): the trailing part of the full backward sweep,
  /// exact for those rows (they depend on no earlier row); rows before from are not touched.
  void backwardSolve(double* b, int from = 0) const;
  /// y = A x using the stored (unfactorised) symmetric values.
  void multiply(const double* x, double* y) const;
  bool factorized() const { return factorized_; }
  /// After new values were written through data() (setZero() does this itself).
  void markUnfactorized() { factorized_ = false; }

 private:
  int n_ = 0;
  std::vector<int> first_;          // (n) first stored column of each row
  std::vector<std::size_t> diag_;   // (n) position of the diagonal of each row in values_
  std::vector<double> values_;      // (profile) the rows' envelope, row after row
  // (n) 1 / D_i, written by the factorisation next to D_i on the diagonal (the multiplies of the
  // factorisation and of diagonalSolve use it instead of dividing by D_i)
  std::vector<double> inv_d_;
  // factorisation scratch, sized at construction: g(i, k) = L(i, k) D(k) of the rows being
  // factorised, kMaxFactorGroup rows of stride_ = bandwidth() entries
  std::vector<double> work_;
  std::size_t stride_ = 0;
  bool factorized_ = false;
  // consecutive rows with the same first column (a joint's rows) are solved together, up to
  // kMaxGroup at once, and factorised together up to kMaxFactorGroup (a spatial joint's 6)
  static constexpr int kMaxGroup = 3;
  static constexpr int kMaxFactorGroup = 6;
  template <bool Drop, bool Fwd>
  FactorStatus factor(double tol, std::vector<int>* dropped, std::vector<std::vector<double>>* multipliers,
                      double* b);

 public:
  /// Consecutive groups of one shape, found once at construction (the whole factorisation and
  /// the whole sweeps go over these, reading no index but the run's): `groups` groups of `rows`
  /// rows each with `before` = i0 - first(i0) columns before the group, the first group's first
  /// row i0 (backward runs: the groups in the order the backward sweep takes them, from the
  /// bottom up, i0 the first one's first row and each next group `rows` rows above).
  /// simple (factor runs): every column j before each group has first(j) <= first(group), so
  /// the group reads each of those rows from its first column on.
  struct GroupRun {
    int i0, groups, rows, before;
    bool simple;
  };
  const std::vector<GroupRun>& factorRuns() const { return factor_runs_; }
  const std::vector<GroupRun>& forwardRuns() const { return forward_runs_; }
  const std::vector<GroupRun>& backwardRuns() const { return backward_runs_; }

 private:
  std::vector<GroupRun> factor_runs_, forward_runs_, backward_runs_;
  void findRuns();
};

}  // namespace skymbd::linalg
