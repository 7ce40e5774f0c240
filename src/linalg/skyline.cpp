#include "linalg/skyline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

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
  inv_d_.assign(static_cast<std::size_t>(n_), 0.0);
  stride_ = static_cast<std::size_t>(bandwidth());
  work_.assign(kMaxFactorGroup * stride_, 0.0);
  findRuns();
}

void SkylineMatrix::findRuns() {
  factor_runs_.clear();
  forward_runs_.clear();
  backward_runs_.clear();
  // a group joins the last run when it has the run's shape (groups tile the rows, so it is the
  // next one in the run's direction)
  const auto add = [](std::vector<GroupRun>& runs, int i0, int rows, int before, bool simple) {
    if (!runs.empty()) {
      GroupRun& last = runs.back();
      if (last.rows == rows && last.before == before && last.simple == simple) {
        ++last.groups;
        return;
      }
    }
    runs.push_back({i0, 1, rows, before, simple});
  };
  // the groups factor() and the sweeps take: rows with the same first column as row i, up to
  // max of them, going by step (+1 down, -1 up) and stopping before row `end`
  const auto groupSize = [&](int i, int max, int step, int end) {
    int r = 1;
    while (r < max && i + step * r != end && first_[i + step * r] == first_[i]) ++r;
    return r;
  };
  // top down: up to kMaxFactorGroup rows for the factorisation, kMaxGroup for the forward sweep
  for (int i = 0; i < n_;) {
    const int f = first_[i], r = groupSize(i, kMaxFactorGroup, 1, n_);
    bool simple = true;
    for (int j = f; j < i && simple; ++j) simple = first_[j] <= f;
    add(factor_runs_, i, r, i - f, simple);
    i += r;
  }
  for (int i = 0, r; i < n_; i += r) {
    r = groupSize(i, kMaxGroup, 1, n_);
    add(forward_runs_, i, r, i - first_[i], true);
  }
  // the backward sweep's bottom up, row 0 not in any (it has no column before it to update)
  for (int e = n_ - 1; e > 0;) {
    const int i0 = e - groupSize(e, kMaxGroup, -1, 0) + 1;
    add(backward_runs_, i0, e - i0 + 1, i0 - first_[e], true);
    e = i0 - 1;
  }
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

FactorStatus SkylineMatrix::factorize(double pivot_tol) {
  return factor<false, false>(pivot_tol, nullptr, nullptr, nullptr);
}

FactorStatus SkylineMatrix::factorizeForward(double* b, double pivot_tol) {
  return factor<false, true>(pivot_tol, nullptr, nullptr, b);
}

FactorStatus SkylineMatrix::factorizeDroppingDependent(double tol, std::vector<int>& dropped,
                                                       std::vector<std::vector<double>>& dropped_multipliers) {
  dropped.clear();
  dropped_multipliers.clear();
  return factor<true, false>(tol, &dropped, &dropped_multipliers, nullptr);
}

// The kernels below work on rows of 2 to 12 entries: GCC's vectoriser turns their loops into
// 2-wide loops with peeling and tails that cost more than they save there.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC push_options
#pragma GCC optimize("no-tree-vectorize")
#endif

namespace {

// The sweeps go over groups of rows with the same first column, like the factorisation, and
// keep the values of the two rows before the group in registers (c1: row i0 - 1, c2: row i0 - 2):
// the group's first rows need them right after they are written, which through memory would
// put a store-to-load forwarding on every row's critical path.

// Forward sweep over rows i0 .. i0+R-1 with first column f, from column k0 (>= f) on:
// z_i = b_i - sum_k L(i,k) z_k, the sum in ascending k. c1, c2 in: z_{i0-1}, z_{i0-2} (read
// when k0 <= i0 - 1, i0 - 2); out: those of the next group. M >= 0: i0 - f as a constant;
// Full: k0 = f.
template <int R, int M = -1, bool Full = false>
[[gnu::always_inline]] inline void forwardGroup(const double* __restrict row0, double* __restrict x, int i0, int f, int k0, double& c1,
                         double& c2) {
  const int m0 = M >= 0 ? M : i0 - f;
  const int u0 = Full ? 0 : k0 - f;  // columns f + u, u >= u0
  const double* row[R];  // row[r][u] = L(i0 + r, f + u)
  row[0] = row0;
  for (int r = 1; r < R; ++r) row[r] = row[r - 1] + (m0 + r);
  double s[R];
  for (int r = 0; r < R; ++r) s[r] = 0.0;
  for (int u = u0; u < m0 - 2; ++u) {
    const double z = x[f + u];
    for (int r = 0; r < R; ++r) s[r] += row[r][u] * z;
  }
  if (u0 <= m0 - 2)
    for (int r = 0; r < R; ++r) s[r] += row[r][m0 - 2] * c2;
  if (u0 <= m0 - 1)
    for (int r = 0; r < R; ++r) s[r] += row[r][m0 - 1] * c1;
  double z[R];
  for (int q = 0; q < R; ++q) {
    double sq = s[q];
    for (int c = 0; c < q; ++c) sq += row[q][m0 + c] * z[c];
    z[q] = x[i0 + q] - sq;
    x[i0 + q] = z[q];
  }
  if constexpr (R >= 2) {
    c2 = z[R - 2];
  } else {
    c2 = c1;
  }
  c1 = z[R - 1];
}

// One factorisation pass: the arrays, the smallest pivot ratio so far, and the failure if any.
struct Pass {
  double* a;                 // the profile array
  double* inv;               // (n) 1 / D
  double* g;                 // scratch: the g(i, .) of the rows of a group, `stride` apart
  std::size_t stride;
  const int* first;
  const std::size_t* diag;
  double tol;
  // the smallest ratio d / A(i,i) so far, kept as m = min d / zero with zero = tol |A(i,i)|
  // (already at hand): a multiply and a compare per row, a division only when it falls
  double m;
  int min_row = -1;
  double inv_last = 0.0;     // inv[i0 - 1] of the group being factorised, in a register
  std::vector<int>* dropped;
  std::vector<std::vector<double>>* multipliers;
  FactorStatus fail;
  // factorizeForward(b, tol): the forward sweep L z = b group by group behind the factorisation, and
  // the z of the two rows before the next group (as forwardSolve keeps them)
  double* b = nullptr;
  double c1 = 0.0, c2 = 0.0;
};

// The pivot d of row i (row[len] its diagonal) that is not plainly good: fails, or (Drop) is
// dropped. The checks, in this order, are those of the factorisation's definition.
template <bool Drop>
[[gnu::noinline, gnu::cold]] bool checkPivot(Pass& p, int i, double* row, int len, double d, double zero,
                                             bool zero_diagonal, double& inv_i) {
  using Code = FactorStatus::Code;
  if (!std::isfinite(d)) {
    p.fail = {Code::not_finite, i, d, p.m * p.tol, p.min_row};
    return false;
  }
  if constexpr (Drop) {
    if (zero_diagonal || std::abs(d) <= zero) {
      p.dropped->push_back(i);
      p.multipliers->emplace_back(row, row + len);
      std::fill(row, row + len, 0.0);
      row[len] = 1.0;
      // while the pass runs, 1 / D = 0: the multipliers L(k, i) of the rows below come out 0, so
      // the dropped row takes no part (set to 1 / D = 1 when the pass ends)
      inv_i = p.inv[i] = 0.0;
      return true;
    }
  } else {
    (void)zero_diagonal;
    if (std::abs(d) <= zero) {
      p.fail = {Code::zero_pivot, i, d, 0.0, i};
      return false;
    }
  }
  if (d < 0.0) {
    p.fail = {Code::not_positive, i, d, p.m * p.tol, p.min_row};
    return false;
  }
  if (d < p.m * zero) {
    p.m = d / zero;
    p.min_row = i;
  }
  row[len] = d;
  inv_i = p.inv[i] = 1.0 / d;
  return true;
}

// The pivot d of row i: D(i) = d and 1 / D(i) stored (and returned in inv_i), or the row checked
// as above.
template <bool Drop>
[[gnu::always_inline]] inline bool finishRow(Pass& p, int i, double* row, int len, double d, double zero, bool zero_diagonal,
                      double& inv_i) {
  // d > zero >= 0 and finite: none of the checks fires (a zero diagonal gives d <= 0)
  if (__builtin_expect(d > zero && d <= std::numeric_limits<double>::max() && !(Drop && zero_diagonal), 1)) {
    // d / zero < m without a division (zero > 0)
    if (__builtin_expect(d < p.m * zero, 0)) {
      p.m = d / zero;
      p.min_row = i;
    }
    row[len] = d;
    inv_i = p.inv[i] = 1.0 / d;
    return true;
  }
  return checkPivot<Drop>(p, i, row, len, d, zero, zero_diagonal, inv_i);
}

// Rows i0 .. i0+R-1, all with first column f (the rows of a joint), factorised together:
//   g(i,j) = A(i,j) - sum_{k<j} g(i,k) L(j,k),  L(i,j) = g(i,j) / D(j),  D(i) = A(i,i) - sum_j g(i,j)^2 / D(j)
// (the up-looking Crout LDL^T, row by row, each sum in ascending k; / D(j) is a multiply by the
// stored 1 / D(j)). Over the columns f .. i0-1 the rows share the rows j they need, so those are
// read once for all R; then row i0+q takes the columns i0 .. i0+q-1, the group's rows before it,
// once they are final. The g(i, .) go to the scratch, L(i, .) to the row, as soon as each is
// known, so that each row is one pass over its entries.
//
// M >= 0: the count i0 - f of columns before the group as a constant, for the short rows that
// are most of C (loops of known length, unrolled); M = -1: any count. Simple: the rows j of
// those columns all start at or before f (SkylineMatrix::GroupRun::simple), so first(j) is not
// read. row0: A(i0, f), where the group's rows start.
template <int R, bool Drop, int M, bool Simple>
[[gnu::always_inline]] inline bool factorGroup(Pass& p, int i0, int f, double* row0) {
  double* __restrict a = p.a;
  const double* __restrict inv = p.inv;
  double* __restrict g = p.g;
  const int* __restrict first = p.first;
  const std::size_t* __restrict diag = p.diag;
  const std::size_t stride = p.stride;
  const int m0 = M >= 0 ? M : i0 - f;
  double* row[R];  // row[r][u] = A(i0 + r, f + u); the rows are contiguous, row r has m0 + r + 1 entries
  row[0] = row0;
  for (int r = 1; r < R; ++r) row[r] = row[r - 1] + (m0 + r);
  double d[R], zero[R];
  bool zero_diagonal[R];
  for (int r = 0; r < R; ++r) {
    const double aii = row[r][m0 + r];
    d[r] = aii;
    zero_diagonal[r] = aii == 0.0;
    // zero relative to the row's own diagonal, so that scale elsewhere does not matter
    zero[r] = p.tol * (aii != 0.0 ? std::abs(aii) : 1.0);
  }
  // column j = f + t before the group, shared by its rows; iv = 1 / D(j)
  // with M a constant, the group's g(i, .) and L(i, .) stay in registers (gl, ll) where they are
  // read back: the rows after them need them right after they are written, and through memory
  // each would put a store-to-load forwarding on the chain of dependent operations
  constexpr bool kLocal = M >= 0 && Simple;
  // (factorizeDroppingDependent zeroes a dropped row in memory, which the copies would not see:
  // it takes the general code, M = -1)
  static_assert(!(kLocal && Drop));
  constexpr int kCols = (M >= 0 ? M : 0) + R;
  double gl[R][kCols], ll[R][kCols];
  const auto G = [&](int r, int u) -> double& {
    if constexpr (kLocal) return gl[r][u];
    else return g[r * stride + u];
  };
  auto column = [&](int t, double iv) __attribute__((always_inline)) {
    const int j = f + t;
    int u0 = 0;
    if constexpr (!Simple) {
      const int fj = first[j];
      u0 = fj > f ? fj - f : 0;
    } else {
      (void)first;
    }
    const double* lj = a + diag[j] - (j - f);  // lj[u] = L(j, f + u), u >= u0 (diag[j] >= j)
    double s[R];
    for (int r = 0; r < R; ++r) s[r] = 0.0;
    for (int u = u0; u < t; ++u) {
      const double x = lj[u];
      for (int r = 0; r < R; ++r) s[r] += G(r, u) * x;
    }
    for (int r = 0; r < R; ++r) {
      const double gv = row[r][t] - s[r];
      G(r, t) = gv;
      double l = gv * iv;
      if constexpr (Drop) l += 0.0;  // L(i, j) = +0 below a dropped row j, not -0
      row[r][t] = l;
      if constexpr (kLocal) ll[r][t] = l;
      // g L = g^2 / D(j): g^2 first, so that only a multiply stands between 1 / D(j) and d
      d[r] -= (gv * gv) * iv;
    }
  };
  // (1 / D of row i0 - 1, just factorised, from a register)
  for (int t = 0; t < m0; ++t) column(t, t == m0 - 1 ? p.inv_last : inv[f + t]);
  double iv[R];
  if (!finishRow<Drop>(p, i0, row[0], m0, d[0], zero[0], zero_diagonal[0], iv[0])) return false;
  // the group's own columns: row i0+q after rows i0 .. i0+q-1
  for (int q = 1; q < R; ++q) {
    for (int c = 0; c < q; ++c) {
      const int t = m0 + c;
      const double* lj = row[c];  // L(i0 + c, f + u), u < t
      double s = 0.0;
      for (int u = 0; u < t; ++u) s += G(q, u) * (kLocal ? ll[c][u] : lj[u]);
      const double gv = row[q][t] - s;
      G(q, t) = gv;
      double l = gv * iv[c];
      if constexpr (Drop) l += 0.0;
      row[q][t] = l;
      if constexpr (kLocal) ll[q][t] = l;
      d[q] -= (gv * gv) * iv[c];
    }
    if (!finishRow<Drop>(p, i0 + q, row[q], m0 + q, d[q], zero[q], zero_diagonal[q], iv[q])) return false;
  }
  p.inv_last = iv[R - 1];
  return true;
}

// The groups of one run (SkylineMatrix::GroupRun), one after another: the rows of each next
// group start right after the last one's.
// Fwd: each group's forward sweep right after its factorisation, on p.b.
template <int R, bool Drop, int M, bool Simple, bool Fwd>
bool factorRun(Pass& p, const SkylineMatrix::GroupRun& run) {
  const int m0 = M >= 0 ? M : run.before;
  const std::ptrdiff_t step = R * m0 + R * (R + 1) / 2;
  int i0 = run.i0;
  double* row0 = p.a + p.diag[i0] - m0;
  for (int k = 0; k < run.groups; ++k, i0 += R, row0 += step) {
    if (!factorGroup<R, Drop, M, Simple>(p, i0, i0 - m0, row0)) return false;
    if constexpr (Fwd) forwardGroup<R, M, true>(row0, p.b, i0, i0 - m0, i0 - m0, p.c1, p.c2);
  }
  return true;
}

// factorRun with the count of columns before the group made a constant where it is small (in
// factorize(); factorizeDroppingDependent, not timed, takes the general code)
template <int R, bool Drop, bool Simple, bool Fwd>
bool factorRunOf(Pass& p, const SkylineMatrix::GroupRun& run) {
  if constexpr (!Drop) {
    switch (run.before) {
      case 0: return factorRun<R, Drop, 0, true, Fwd>(p, run);  // (no column before the group)
      case 1: return factorRun<R, Drop, 1, Simple, Fwd>(p, run);
      case 2: return factorRun<R, Drop, 2, Simple, Fwd>(p, run);
      case 3: return factorRun<R, Drop, 3, Simple, Fwd>(p, run);
      case 4: return factorRun<R, Drop, 4, Simple, Fwd>(p, run);
      case 5:
        if constexpr (R >= 3) return factorRun<R, Drop, 5, Simple, Fwd>(p, run);  // (a spatial joint's rows after one of 5)
        break;
      case 6:
        if constexpr (R >= 3) return factorRun<R, Drop, 6, Simple, Fwd>(p, run);
        break;
      default: break;
    }
  }
  return factorRun<R, Drop, -1, Simple, Fwd>(p, run);
}

template <bool Drop, bool Simple, bool Fwd>
bool factorRunRows(Pass& p, const SkylineMatrix::GroupRun& run) {
  switch (run.rows) {  // (1 ... kMaxFactorGroup = 6)
    case 1: return factorRunOf<1, Drop, Simple, Fwd>(p, run);
    case 2: return factorRunOf<2, Drop, Simple, Fwd>(p, run);
    case 3: return factorRunOf<3, Drop, Simple, Fwd>(p, run);
    case 4: return factorRunOf<4, Drop, Simple, Fwd>(p, run);
    case 5: return factorRunOf<5, Drop, Simple, Fwd>(p, run);
    default: return factorRunOf<6, Drop, Simple, Fwd>(p, run);
  }
}

}  // namespace

template <bool Drop, bool Fwd>
FactorStatus SkylineMatrix::factor(double pivot_tol, std::vector<int>* dropped,
                                   std::vector<std::vector<double>>* multipliers, double* b) {
  Pass p{values_.data(), inv_d_.data(), work_.data(), stride_, first_.data(), diag_.data(), pivot_tol,
         1.0 / pivot_tol, -1, 0.0, dropped, multipliers, {}, b};
  bool ok = true;
  static_assert(kMaxFactorGroup == 6);
  // (the sums run in the same order whatever the grouping: the factors, and the forward sweep's
  // z, are the same bits)
  for (const GroupRun& run : factor_runs_) {
    ok = run.simple ? factorRunRows<Drop, true, Fwd>(p, run) : factorRunRows<Drop, false, Fwd>(p, run);
    if (!ok) break;
  }
  if constexpr (Drop) {
    for (int k : *dropped) inv_d_[k] = 1.0;  // D = 1 on a dropped row
  }
  if (!ok) return p.fail;
  factorized_ = true;
  FactorStatus st;
  st.min_ratio = p.m * pivot_tol;
  st.min_row = p.min_row;
  return st;
}

template FactorStatus SkylineMatrix::factor<false, false>(double, std::vector<int>*, std::vector<std::vector<double>>*,
                                                          double*);
template FactorStatus SkylineMatrix::factor<false, true>(double, std::vector<int>*, std::vector<std::vector<double>>*,
                                                         double*);
template FactorStatus SkylineMatrix::factor<true, false>(double, std::vector<int>*, std::vector<std::vector<double>>*,
                                                         double*);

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

namespace {

// Backward (column) sweep over rows i0 .. i0+R-1 with first column f, descending: x_k -= L(i,k) x_i
// for k in [k0, i) (k0 >= f), row i after the rows below it, as the plain sweep does them.
// c1, c2 in: x_{i0+R-1} (final) and x_{i0+R-2} as it stands (copies of b's); out: x_{i0-1}
// (final) and x_{i0-2} as they stand after this group, where row i0 - 1, i0 - 2 is >= from.
// M, Full as in forwardGroup.
template <int R, int M = -1, bool Full = false>
[[gnu::always_inline]] inline void backwardGroup(const double* __restrict row0, double* __restrict x, int i0, int f, int k0, int from,
                          double& c1, double& c2) {
  const int m0 = M >= 0 ? M : i0 - f;
  const int u0 = Full ? 0 : k0 - f;
  const double* row[R];
  row[0] = row0;
  for (int r = 1; r < R; ++r) row[r] = row[r - 1] + (m0 + r);
  double y[R];
  for (int q = 0; q < R - 2; ++q) y[q] = x[i0 + q];
  if constexpr (R >= 2) y[R - 2] = c2;
  y[R - 1] = c1;
  for (int q = R - 1; q >= 0; --q) {
    const double xq = y[q];
    x[i0 + q] = xq;
    for (int c = 0; c < q; ++c) y[c] -= row[q][m0 + c] * xq;
  }
  for (int u = u0; u < m0 - 2; ++u) {
    double v = x[f + u];
    for (int q = R - 1; q >= 0; --q) v -= row[q][u] * y[q];
    x[f + u] = v;
  }
  double n2 = 0.0;
  if (u0 <= m0 - 2) {
    double v = x[i0 - 2];
    for (int q = R - 1; q >= 0; --q) v -= row[q][m0 - 2] * y[q];
    x[i0 - 2] = v;
    n2 = v;
  } else if (i0 - 2 >= from) {
    n2 = x[i0 - 2];
  }
  // row i0 - 1: with R = 1 it is row e - 1, whose value is c2
  double n1 = 0.0;
  if (u0 <= m0 - 1) {
    double v = R == 1 ? c2 : x[i0 - 1];
    for (int q = R - 1; q >= 0; --q) v -= row[q][m0 - 1] * y[q];
    x[i0 - 1] = v;
    n1 = v;
  } else if (i0 - 1 >= from) {
    n1 = R == 1 ? c2 : x[i0 - 1];
  }
  c1 = n1;
  c2 = n2;
}

// The whole sweeps over the runs (SkylineMatrix::GroupRun): the groups of a run one after
// another, forward down and backward up the rows, each group's rows next to the last one's.
template <int R, int M, bool Backward>
void sweepRun(const double* a, const std::size_t* diag, double* x, const SkylineMatrix::GroupRun& run, double& c1,
              double& c2) {
  const int m0 = M >= 0 ? M : run.before;
  const std::ptrdiff_t step = (Backward ? -1 : 1) * (R * m0 + R * (R + 1) / 2);
  int i0 = run.i0;
  const double* row0 = a + diag[i0] - m0;
  for (int k = 0; k < run.groups; ++k, i0 += Backward ? -R : R, row0 += step) {
    if constexpr (Backward) backwardGroup<R, M, true>(row0, x, i0, i0 - m0, i0 - m0, 0, c1, c2);
    else forwardGroup<R, M, true>(row0, x, i0, i0 - m0, i0 - m0, c1, c2);
  }
}

// f(rows, before) with both integral constants where small (before -1: any count)
template <class F>
void withRunShape(const SkylineMatrix::GroupRun& run, F&& f) {
  const auto rows = [&](auto r) {
    switch (run.before) {
      case 0: f(r, std::integral_constant<int, 0>{}); return;
      case 1: f(r, std::integral_constant<int, 1>{}); return;
      case 2: f(r, std::integral_constant<int, 2>{}); return;
      case 3: f(r, std::integral_constant<int, 3>{}); return;
      case 4: f(r, std::integral_constant<int, 4>{}); return;
      case 5: f(r, std::integral_constant<int, 5>{}); return;
      default: f(r, std::integral_constant<int, -1>{}); return;
    }
  };
  switch (run.rows) {  // (1 ... kMaxGroup = 3)
    case 1: rows(std::integral_constant<int, 1>{}); break;
    case 2: rows(std::integral_constant<int, 2>{}); break;
    default: rows(std::integral_constant<int, 3>{}); break;
  }
}

}  // namespace

void SkylineMatrix::forwardSolve(double* b, int from, bool tail_only) const {
  const double* a = values_.data();
  const int* first = first_.data();
  const std::size_t* diag = diag_.data();
  // z_{i0-1}, z_{i0-2} before the first group: b's (read only where the rows are read)
  double c1 = 0.0, c2 = 0.0;
  if (from == 0 && !tail_only) {
    static_assert(kMaxGroup == 3);
    for (const GroupRun& run : forward_runs_)
      withRunShape(run, [&](auto r, auto m) { sweepRun<r(), m(), false>(a, diag, b, run, c1, c2); });
    return;
  }
  if (!tail_only && from <= n_) {
    if (from >= 1) c1 = b[from - 1];
    if (from >= 2) c2 = b[from - 2];
  }
  for (int i0 = from; i0 < n_;) {
    const int f = first[i0];
    int r = 1;
    while (r < kMaxGroup && i0 + r < n_ && first[i0 + r] == f) ++r;
    const int k0 = tail_only ? std::max(f, from) : f;
    const double* row0 = a + diag[i0] - (i0 - f);
    switch (r) {
      case 1: forwardGroup<1>(row0, b, i0, f, k0, c1, c2); break;
      case 2: forwardGroup<2>(row0, b, i0, f, k0, c1, c2); break;
      default: forwardGroup<3>(row0, b, i0, f, k0, c1, c2); break;
    }
    i0 += r;
  }
}

void SkylineMatrix::backwardSolve(double* b, int from) const {
  const double* a = values_.data();
  const int* first = first_.data();
  const std::size_t* diag = diag_.data();
  // groups of rows sharing their first column, from the last row up, all of them above `from`
  int e = n_ - 1;
  if (e <= from) return;
  double c1 = b[e], c2 = b[e - 1];  // (e - 1 >= from >= 0)
  if (from == 0) {
    for (const GroupRun& run : backward_runs_)
      withRunShape(run, [&](auto r, auto m) { sweepRun<r(), m(), true>(a, diag, b, run, c1, c2); });
    return;
  }
  while (e > from) {
    const int f = first[e];
    int r = 1;
    while (r < kMaxGroup && e - r > from && first[e - r] == f) ++r;
    const int i0 = e - r + 1;
    const int k0 = std::max(f, from);
    const double* row0 = a + diag[i0] - (i0 - f);
    switch (r) {
      case 1: backwardGroup<1>(row0, b, i0, f, k0, from, c1, c2); break;
      case 2: backwardGroup<2>(row0, b, i0, f, k0, from, c1, c2); break;
      default: backwardGroup<3>(row0, b, i0, f, k0, from, c1, c2); break;
    }
    e = i0 - 1;
  }
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC pop_options
#endif

void SkylineMatrix::diagonalSolve(double* b, int from) const {
  const double* __restrict inv = inv_d_.data();
  double* __restrict x = b;
  for (int i = from; i < n_; ++i) x[i] *= inv[i];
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
