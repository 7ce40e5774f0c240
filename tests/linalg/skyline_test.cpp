// Skyline LDL^T against a dense LDL^T written here, on random SPD matrices of many envelopes.
#include "linalg/skyline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

using skymbd::linalg::FactorStatus;
using skymbd::linalg::SkylineMatrix;

// dense row-major LDL^T without pivoting: a (n x n) -> L (unit lower), d
void denseLdlt(std::vector<double> a, int n, std::vector<double>& L, std::vector<double>& d) {
  L.assign(static_cast<std::size_t>(n * n), 0.0);
  d.assign(static_cast<std::size_t>(n), 0.0);
  for (int j = 0; j < n; ++j) {
    double s = a[j * n + j];
    for (int k = 0; k < j; ++k) s -= L[j * n + k] * L[j * n + k] * d[k];
    d[j] = s;
    L[j * n + j] = 1.0;
    for (int i = j + 1; i < n; ++i) {
      double t = a[i * n + j];
      for (int k = 0; k < j; ++k) t -= L[i * n + k] * L[j * n + k] * d[k];
      L[i * n + j] = t / d[j];
    }
  }
}

// random envelope and an SPD matrix inside it: B B^T restricted is not SPD in general, so build
// A = diagonally dominant symmetric with random entries inside the envelope
struct Case {
  std::vector<int> first;
  std::vector<double> dense;
  int n;
};

Case randomCase(std::mt19937_64& rng, int n, int max_band) {
  Case c;
  c.n = n;
  std::uniform_int_distribution<int> band(0, max_band);
  std::uniform_real_distribution<double> val(-1.0, 1.0);
  c.first.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) c.first[i] = std::max(0, i - band(rng));
  c.dense.assign(static_cast<std::size_t>(n * n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = c.first[i]; j < i; ++j) {
      // leave holes inside the envelope too
      const double v = (rng() % 4 == 0) ? 0.0 : val(rng);
      c.dense[i * n + j] = c.dense[j * n + i] = v;
    }
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int j = 0; j < n; ++j) s += std::abs(c.dense[i * n + j]);
    c.dense[i * n + i] = s + 0.1 + std::abs(val(rng));
  }
  return c;
}

SkylineMatrix load(const Case& c) {
  SkylineMatrix a(c.first);
  for (int i = 0; i < c.n; ++i)
    for (int j = c.first[i]; j <= i; ++j) a.at(i, j) = c.dense[i * c.n + j];
  return a;
}

TEST(Skyline, ProfileAndDiagonalPositions) {
  SkylineMatrix a({0, 0, 1, 0});
  EXPECT_EQ(a.profile(), 1u + 2u + 2u + 4u);
  EXPECT_EQ(a.diagPositions()[0], 0u);
  EXPECT_EQ(a.diagPositions()[1], 2u);
  EXPECT_EQ(a.diagPositions()[2], 4u);
  EXPECT_EQ(a.diagPositions()[3], 8u);
  EXPECT_EQ(a.bandwidth(), 3);
}

TEST(Skyline, FactorsEqualDenseLdltOnRandomEnvelopes) {
  std::mt19937_64 rng(12345);
  int cases = 0;
  for (int n : {1, 2, 3, 5, 8, 13, 40, 100}) {
    for (int max_band : {0, 1, 2, 5, 20, 200}) {
      for (int rep = 0; rep < 4; ++rep) {
        Case c = randomCase(rng, n, max_band);
        SkylineMatrix a = load(c);
        ASSERT_TRUE(a.factorize().ok());
        std::vector<double> L, d;
        denseLdlt(c.dense, n, L, d);
        double lmax = 0.0, dmax = 0.0, lerr = 0.0, derr = 0.0;
        for (int i = 0; i < n; ++i) {
          dmax = std::max(dmax, std::abs(d[i]));
          derr = std::max(derr, std::abs(a.at(i, i) - d[i]));
          for (int j = 0; j < i; ++j) {
            lmax = std::max(lmax, std::abs(L[i * n + j]));
            // outside the envelope L must vanish (fill stays inside the skyline)
            const double lij = a.inEnvelope(i, j) ? a.at(i, j) : 0.0;
            lerr = std::max(lerr, std::abs(lij - L[i * n + j]));
          }
        }
        EXPECT_LE(derr, 1e-12 * dmax) << "n=" << n << " band=" << max_band;
        EXPECT_LE(lerr, 1e-12 * std::max(1.0, lmax)) << "n=" << n << " band=" << max_band;
        // solve against the dense product
        std::vector<double> x(static_cast<std::size_t>(n)), b(static_cast<std::size_t>(n), 0.0);
        for (int i = 0; i < n; ++i) x[i] = std::sin(1.0 + i);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) b[i] += c.dense[i * n + j] * x[j];
        a.solveInPlace(b.data());
        double xerr = 0.0;
        for (int i = 0; i < n; ++i) xerr = std::max(xerr, std::abs(b[i] - x[i]));
        EXPECT_LE(xerr, 1e-12) << "n=" << n << " band=" << max_band;
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 8 * 6 * 4);
}

// The partial sweeps against the full solve: (a) b zero before `from` gives the tail of the
// solution from the tail alone; (b) a forward sweep rerun from `from` after the tail of b
// changed equals a new full forward sweep.
TEST(Skyline, PartialSweepsReproduceTheFullSolveOnTheTail) {
  std::mt19937_64 rng(99);
  int cases = 0;
  for (int n : {1, 4, 13, 60}) {
    for (int max_band : {0, 2, 7, 60}) {
      Case c = randomCase(rng, n, max_band);
      SkylineMatrix a = load(c);
      ASSERT_TRUE(a.factorize().ok());
      for (int from = 0; from < n; from += std::max(1, n / 5)) {
        std::vector<double> b(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) b[i] = i < from ? 0.0 : std::cos(0.3 * i + from);
        std::vector<double> full = b, tail = b;
        a.solveInPlace(full.data());
        for (int i = 0; i < from; ++i) tail[i] = 1e300;  // must not be read
        a.forwardSolve(tail.data(), from, true);
        a.diagonalSolve(tail.data(), from);
        a.backwardSolve(tail.data(), from);
        for (int i = 0; i < from; ++i) EXPECT_EQ(tail[i], 1e300) << "row " << i << " touched";
        for (int i = from; i < n; ++i) EXPECT_NEAR(tail[i], full[i], 1e-12) << "n=" << n << " from=" << from;

        // (b): forward on b1, then the tail of b changes to b2's and the sweep is rerun from `from`
        std::vector<double> b1(static_cast<std::size_t>(n)), b2(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
          b1[i] = std::sin(1.0 + i);
          b2[i] = i < from ? b1[i] : std::sin(2.0 + 3.0 * i);
        }
        std::vector<double> z = b1, ref = b2;
        a.forwardSolve(z.data());
        for (int i = from; i < n; ++i) z[i] = b2[i];
        a.forwardSolve(z.data(), from);
        a.forwardSolve(ref.data());
        for (int i = 0; i < n; ++i) EXPECT_EQ(z[i], ref[i]) << "n=" << n << " from=" << from;
        ++cases;
      }
    }
  }
  EXPECT_GE(cases, 40);
}

TEST(Skyline, MultiplyUsesTheSymmetricEnvelope) {
  std::mt19937_64 rng(7);
  Case c = randomCase(rng, 30, 6);
  SkylineMatrix a = load(c);
  std::vector<double> x(30), y(30);
  for (int i = 0; i < 30; ++i) x[i] = 0.1 * i - 1.0;
  a.multiply(x.data(), y.data());
  for (int i = 0; i < 30; ++i) {
    double s = 0.0;
    for (int j = 0; j < 30; ++j) s += c.dense[i * 30 + j] * x[j];
    EXPECT_NEAR(y[i], s, 1e-13);
  }
}

TEST(Skyline, SingularMatrixReportsZeroPivot) {
  // [1 1; 1 1] is singular
  SkylineMatrix a({0, 0});
  a.at(0, 0) = 1.0;
  a.at(1, 0) = 1.0;
  a.at(1, 1) = 1.0;
  const FactorStatus st = a.factorize();
  EXPECT_EQ(st.code, FactorStatus::Code::zero_pivot);
  EXPECT_EQ(st.pivot, 1);
  EXPECT_NE(st.message().find("zero pivot at row 1"), std::string::npos);
}

TEST(Skyline, IndefiniteMatrixReportsNegativePivot) {
  SkylineMatrix a({0, 0, 1});
  a.at(0, 0) = 1.0;
  a.at(1, 0) = 2.0;
  a.at(1, 1) = 1.0;  // d1 = 1 - 4 = -3
  a.at(2, 1) = 0.5;
  a.at(2, 2) = 1.0;
  const FactorStatus st = a.factorize();
  EXPECT_EQ(st.code, FactorStatus::Code::not_positive);
  EXPECT_EQ(st.pivot, 1);
  EXPECT_DOUBLE_EQ(st.value, -3.0);
}

TEST(Skyline, NonFiniteEntryIsReportedNotPropagated) {
  SkylineMatrix a({0, 0});
  a.at(0, 0) = 1.0;
  a.at(1, 0) = std::nan("");
  a.at(1, 1) = 1.0;
  const FactorStatus st = a.factorize();
  EXPECT_FALSE(st.ok());
  EXPECT_EQ(st.code, FactorStatus::Code::not_finite);
}

// ---- envelopes of joint blocks: runs of consecutive rows sharing their first column ----
//
// factorize() takes consecutive rows with the same first column together (a joint's rows, up to
// a few at a time); these envelopes exercise that path: blocks of 1..6 rows (longer runs are
// split), blocks whose first column reaches back to before, into, or not at all beyond the
// previous block, and single rows with their own first column in between.

// first columns of a random block envelope of n rows
std::vector<int> blockEnvelope(std::mt19937_64& rng, int n, int max_reach) {
  std::vector<int> first(static_cast<std::size_t>(n));
  std::uniform_int_distribution<int> size(1, 6), reach(0, max_reach), coin(0, 3);
  for (int i0 = 0; i0 < n;) {
    const int r = std::min(size(rng), n - i0);
    const int f = std::max(0, i0 - reach(rng));
    for (int q = 0; q < r; ++q) first[i0 + q] = f;
    // now and then a row in the block with its own first column (the block broken up)
    if (r > 2 && coin(rng) == 0) first[i0 + r - 1] = std::max(0, i0 + r - 1 - reach(rng));
    i0 += r;
  }
  return first;
}

// SPD (diagonally dominant) matrix in the envelope `first`, with holes
Case caseOn(std::mt19937_64& rng, const std::vector<int>& first) {
  Case c;
  c.n = static_cast<int>(first.size());
  c.first = first;
  const int n = c.n;
  std::uniform_real_distribution<double> val(-1.0, 1.0);
  c.dense.assign(static_cast<std::size_t>(n * n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = c.first[i]; j < i; ++j) {
      const double v = (rng() % 5 == 0) ? 0.0 : val(rng);
      c.dense[i * n + j] = c.dense[j * n + i] = v;
    }
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int j = 0; j < n; ++j) s += std::abs(c.dense[i * n + j]);
    // barely dominant now and then: pivots well below their diagonal
    c.dense[i * n + i] = s + (rng() % 3 == 0 ? 1e-3 : 0.05 + std::abs(val(rng)));
  }
  return c;
}

// The reference: the row-oriented LDL^T of the definition on the dense matrix, with the
// status of factorize() (and, drop_tol > 0, the dropping of factorizeDroppingDependent).
struct Reference {
  std::vector<double> L, d;  // L unit lower (n x n), D; a dropped row: L row 0, D = 1
  FactorStatus st;
  std::vector<int> dropped;
  std::vector<std::vector<double>> multipliers;
};

Reference referenceLdlt(const std::vector<double>& a, const std::vector<int>& first, double tol, bool drop) {
  const int n = static_cast<int>(first.size());
  Reference ref;
  ref.L.assign(static_cast<std::size_t>(n * n), 0.0);
  ref.d.assign(static_cast<std::size_t>(n), 0.0);
  std::vector<double> g(static_cast<std::size_t>(n));
  std::vector<char> gone(static_cast<std::size_t>(n), 0);
  // the smallest d / A(i,i) kept as factorize() keeps it: m = min d / zero, zero = tol |A(i,i)|
  double m = 1.0 / tol;
  int min_row = -1;
  for (int i = 0; i < n; ++i) {
    const double min_ratio = m * tol;
    for (int j = 0; j < i; ++j) {
      double s = 0.0;
      for (int k = 0; k < j; ++k) s += g[k] * ref.L[j * n + k];
      g[j] = a[i * n + j] - s;
    }
    double d = a[i * n + i];
    const double aii = d;
    for (int j = 0; j < i; ++j) {
      const double l = gone[j] ? 0.0 : g[j] / ref.d[j];
      ref.L[i * n + j] = l;
      d -= g[j] * l;
    }
    ref.L[i * n + i] = 1.0;
    const double zero = tol * (aii != 0.0 ? std::abs(aii) : 1.0);
    if (!std::isfinite(d)) {
      ref.st = {FactorStatus::Code::not_finite, i, d, min_ratio, min_row};
      return ref;
    }
    if (drop && (aii == 0.0 || std::abs(d) <= zero)) {
      ref.dropped.push_back(i);
      ref.multipliers.emplace_back(ref.L.begin() + i * n + first[i], ref.L.begin() + i * n + i);
      for (int j = 0; j < i; ++j) ref.L[i * n + j] = 0.0;
      ref.d[i] = 1.0;
      gone[i] = 1;
      continue;
    }
    if (!drop && std::abs(d) <= zero) {
      ref.st = {FactorStatus::Code::zero_pivot, i, d, 0.0, i};
      return ref;
    }
    if (d < 0.0) {
      ref.st = {FactorStatus::Code::not_positive, i, d, min_ratio, min_row};
      return ref;
    }
    if (d < m * zero) m = d / zero, min_row = i;
    ref.d[i] = d;
  }
  ref.st.min_ratio = m * tol;
  ref.st.min_row = min_row;
  return ref;
}

// max |L - L_ref| (envelope entries; 0 outside), max |D - D_ref|, relative to the reference's size
void expectFactorsMatch(const SkylineMatrix& a, const Reference& ref, const char* what) {
  const int n = a.size();
  double lmax = 1.0, dmax = 0.0, lerr = 0.0, derr = 0.0;
  for (int i = 0; i < n; ++i) {
    dmax = std::max(dmax, std::abs(ref.d[i]));
    derr = std::max(derr, std::abs(a.at(i, i) - ref.d[i]));
    for (int j = 0; j < i; ++j) {
      lmax = std::max(lmax, std::abs(ref.L[i * n + j]));
      const double lij = a.inEnvelope(i, j) ? a.at(i, j) : 0.0;
      lerr = std::max(lerr, std::abs(lij - ref.L[i * n + j]));
    }
  }
  EXPECT_LE(derr, 1e-12 * dmax) << what << " n=" << n;
  EXPECT_LE(lerr, 1e-12 * lmax) << what << " n=" << n;
}

TEST(Skyline, BlockEnvelopesFactorAndSolveLikeTheReference) {
  std::mt19937_64 rng(2024);
  int cases = 0, grouped_rows = 0;
  for (int n = 1; n <= 50; ++n) {
    for (int max_reach : {0, 1, 3, 8, 50}) {
      const std::vector<int> first = blockEnvelope(rng, n, max_reach);
      for (int i = 1; i < n; ++i) grouped_rows += first[i] == first[i - 1];
      Case c = caseOn(rng, first);
      SkylineMatrix a = load(c);
      const FactorStatus st = a.factorize();
      ASSERT_TRUE(st.ok()) << st.message();
      ASSERT_TRUE(a.factorized());
      const Reference ref = referenceLdlt(c.dense, first, 1e-13, false);
      ASSERT_TRUE(ref.st.ok());
      expectFactorsMatch(a, ref, "factorize");
      // the smallest pivot ratio and its row
      EXPECT_EQ(st.min_row, ref.st.min_row) << "n=" << n;
      EXPECT_NEAR(st.min_ratio, ref.st.min_ratio, 1e-13) << "n=" << n;
      // the solve against the dense product
      std::vector<double> x(static_cast<std::size_t>(n)), b(static_cast<std::size_t>(n), 0.0);
      for (int i = 0; i < n; ++i) x[i] = std::cos(0.7 * i) + 0.1;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) b[i] += c.dense[i * n + j] * x[j];
      a.solveInPlace(b.data());
      for (int i = 0; i < n; ++i) EXPECT_NEAR(b[i], x[i], 1e-11) << "n=" << n << " row " << i;
      // the diagonal sweep divides by the D on the diagonal
      std::vector<double> y(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) y[i] = 1.0 + i;
      a.diagonalSolve(y.data());
      for (int i = 0; i < n; ++i) EXPECT_NEAR(y[i], (1.0 + i) / a.at(i, i), 1e-15 * std::abs(y[i])) << "row " << i;
      // factorising the same values again gives the same factors exactly
      SkylineMatrix again = load(c);
      again.factorize();
      for (std::size_t p = 0; p < a.profile(); ++p) ASSERT_EQ(again.data()[p], a.data()[p]);
      ++cases;
    }
  }
  EXPECT_EQ(cases, 50 * 5);
  EXPECT_GT(grouped_rows, 1000);  // the envelopes do have runs of rows sharing a first column
}

// factorizeForward: the factors of factorize() and the z of forwardSolve() after it, to the bit,
// on block envelopes and on regular ones (long runs of one group shape, as a chain's C has); the
// runs the sweeps take tile the rows in their groups; a failing pivot is reported as factorize()
// reports it.
TEST(Skyline, FactorizeForwardIsFactorizeThenForwardSolveToTheBit) {
  std::mt19937_64 rng(515);
  int cases = 0, long_runs = 0, not_simple = 0;
  const auto regular = [](int n, int rows, int before) {
    std::vector<int> first(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) first[i] = std::max(0, (i / rows) * rows - before);
    return first;
  };
  for (int n = 1; n <= 60; ++n) {
    std::vector<std::vector<int>> envelopes;
    for (int max_reach : {0, 2, 6, 60}) envelopes.push_back(blockEnvelope(rng, n, max_reach));
    for (int rows : {1, 2, 3, 5, 6})
      for (int before : {0, 1, rows, 2 * rows + 1}) envelopes.push_back(regular(n, rows, before));
    for (const std::vector<int>& first : envelopes) {
      Case c = caseOn(rng, first);
      SkylineMatrix a = load(c), b = load(c);
      std::vector<double> za(static_cast<std::size_t>(n)), zb;
      for (int i = 0; i < n; ++i) za[i] = std::sin(1.3 * i) - 0.2;
      zb = za;
      ASSERT_TRUE(a.factorize().ok());
      a.forwardSolve(za.data());
      const FactorStatus st = b.factorizeForward(zb.data());
      ASSERT_TRUE(st.ok()) << st.message();
      ASSERT_TRUE(b.factorized());
      for (std::size_t p = 0; p < a.profile(); ++p) ASSERT_EQ(b.data()[p], a.data()[p]) << "n=" << n << " entry " << p;
      for (int i = 0; i < n; ++i) ASSERT_EQ(zb[i], za[i]) << "n=" << n << " row " << i;
      // the rest of the solve on either gives the same x
      a.diagonalSolve(za.data());
      a.backwardSolve(za.data());
      b.diagonalSolve(zb.data());
      b.backwardSolve(zb.data());
      for (int i = 0; i < n; ++i) ASSERT_EQ(zb[i], za[i]) << "n=" << n << " row " << i;
      // the runs: every row in one group of each sweep (the backward one leaves row 0 out)
      for (const auto* runs : {&a.factorRuns(), &a.forwardRuns(), &a.backwardRuns()}) {
        std::vector<int> seen(static_cast<std::size_t>(n), 0);
        const bool backward = runs == &a.backwardRuns();
        for (const SkylineMatrix::GroupRun& r : *runs) {
          if (r.groups >= 4) ++long_runs;
          if (!r.simple) ++not_simple;
          // simple says what it should: every row before each group starts at or before it
          for (int g = 0; g < r.groups && !backward; ++g) {
            const int i0 = r.i0 + g * r.rows, f = i0 - r.before;
            bool all = true;
            for (int j = f; j < i0; ++j) all = all && first[j] <= f;
            if (runs == &a.factorRuns()) {
              EXPECT_EQ(r.simple, all) << "n=" << n << " group at " << i0;
            }
          }
          for (int g = 0; g < r.groups; ++g) {
            const int i0 = backward ? r.i0 - g * r.rows : r.i0 + g * r.rows;
            for (int q = 0; q < r.rows; ++q) {
              ASSERT_GE(i0 + q, 0);
              ASSERT_LT(i0 + q, n);
              EXPECT_EQ(first[i0 + q], i0 - r.before) << "n=" << n << " row " << i0 + q;
              ++seen[i0 + q];
            }
          }
        }
        for (int i = backward ? 1 : 0; i < n; ++i) EXPECT_EQ(seen[i], 1) << "n=" << n << " row " << i;
      }
      ++cases;
    }
  }
  EXPECT_EQ(cases, 60 * (4 + 5 * 4));
  EXPECT_GT(long_runs, 500);
  EXPECT_GT(not_simple, 50);  // groups that read first(j) of the rows before them
  // a failing pivot: the same status as factorize()
  Case c = caseOn(rng, blockEnvelope(rng, 30, 4));
  c.dense[17 * c.n + 17] = -50.0;
  SkylineMatrix a = load(c), b = load(c);
  std::vector<double> z(static_cast<std::size_t>(c.n), 1.0);
  const FactorStatus sa = a.factorize(), sb = b.factorizeForward(z.data());
  EXPECT_FALSE(sb.ok());
  EXPECT_EQ(sb.code, sa.code);
  EXPECT_EQ(sb.pivot, sa.pivot);
  EXPECT_EQ(sb.value, sa.value);
}

// The partial sweeps on block envelopes: as in PartialSweepsReproduceTheFullSolveOnTheTail.
TEST(Skyline, PartialSweepsOnBlockEnvelopes) {
  std::mt19937_64 rng(77);
  int cases = 0;
  for (int n : {1, 2, 3, 7, 16, 31, 50}) {
    for (int max_reach : {0, 2, 5, 50}) {
      Case c = caseOn(rng, blockEnvelope(rng, n, max_reach));
      SkylineMatrix a = load(c);
      ASSERT_TRUE(a.factorize().ok());
      for (int from = 0; from < n; ++from) {
        std::vector<double> b(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) b[i] = i < from ? 0.0 : std::sin(0.9 * i + from);
        std::vector<double> full = b, tail = b;
        a.solveInPlace(full.data());
        for (int i = 0; i < from; ++i) tail[i] = std::numeric_limits<double>::quiet_NaN();  // must not be read
        a.forwardSolve(tail.data(), from, true);
        a.diagonalSolve(tail.data(), from);
        a.backwardSolve(tail.data(), from);
        for (int i = 0; i < from; ++i) EXPECT_TRUE(std::isnan(tail[i])) << "row " << i << " touched";
        for (int i = from; i < n; ++i) EXPECT_NEAR(tail[i], full[i], 1e-12) << "n=" << n << " from=" << from;
        // the forward sweep rerun from `from` after the tail changed
        std::vector<double> z(static_cast<std::size_t>(n)), ref(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) z[i] = std::cos(1.0 + i);
        a.forwardSolve(z.data());
        for (int i = 0; i < n; ++i) ref[i] = i < from ? std::cos(1.0 + i) : std::cos(3.0 - i);
        for (int i = from; i < n; ++i) z[i] = ref[i];
        a.forwardSolve(z.data(), from);
        a.forwardSolve(ref.data());
        for (int i = 0; i < n; ++i) EXPECT_EQ(z[i], ref[i]) << "n=" << n << " from=" << from;
        // then diagonal and backward from `from` on the full vector: the tail of the full solve
        std::vector<double> w = z;
        a.diagonalSolve(w.data(), from);
        a.backwardSolve(w.data(), from);
        std::vector<double> wf = z;
        a.diagonalSolve(wf.data());
        a.backwardSolve(wf.data());
        for (int i = from; i < n; ++i) EXPECT_NEAR(w[i], wf[i], 1e-12) << "n=" << n << " from=" << from;
        for (int i = 0; i < from; ++i) EXPECT_EQ(w[i], z[i]) << "row " << i << " touched, from=" << from;
        ++cases;
      }
    }
  }
  EXPECT_GE(cases, 400);
}

// Gram matrices G = L0 D0 L0^T with D0 = 0 on some rows (those rows dependent on earlier ones)
// in block envelopes: the rows dropped, the factors and the multipliers kept as the reference's.
TEST(Skyline, DroppingDependentRowsOnBlockEnvelopesMatchesTheReference) {
  std::mt19937_64 rng(5150);
  std::uniform_real_distribution<double> val(-1.0, 1.0);
  int cases = 0, drops = 0;
  for (int n = 1; n <= 40; ++n) {
    for (int max_reach : {1, 4, 40}) {
      const std::vector<int> first = blockEnvelope(rng, n, max_reach);
      std::vector<double> L0(static_cast<std::size_t>(n * n), 0.0), d0(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) {
        L0[i * n + i] = 1.0;
        for (int j = first[i]; j < i; ++j) L0[i * n + j] = val(rng);
        d0[i] = (i > 0 && rng() % 4 == 0) ? 0.0 : 0.5 + std::abs(val(rng));
      }
      // a zero row now and then (zero diagonal)
      const int zero_row = (n > 3 && rng() % 3 == 0) ? static_cast<int>(rng() % n) : -1;
      Case c;
      c.n = n;
      c.first = first;
      c.dense.assign(static_cast<std::size_t>(n * n), 0.0);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
          if (i == zero_row || j == zero_row) continue;
          double s = 0.0;
          for (int k = 0; k <= j; ++k) s += L0[i * n + k] * d0[k] * L0[j * n + k];
          c.dense[i * n + j] = c.dense[j * n + i] = s;
        }
      SkylineMatrix a = load(c);
      std::vector<int> dropped;
      std::vector<std::vector<double>> mult;
      const FactorStatus st = a.factorizeDroppingDependent(1e-9, dropped, mult);
      const Reference ref = referenceLdlt(c.dense, first, 1e-9, true);
      ASSERT_EQ(st.ok(), ref.st.ok()) << "n=" << n << " " << st.message();
      if (!st.ok()) continue;
      ASSERT_EQ(dropped, ref.dropped) << "n=" << n;
      expectFactorsMatch(a, ref, "dropping");
      ASSERT_EQ(mult.size(), ref.multipliers.size());
      for (std::size_t k = 0; k < mult.size(); ++k) {
        ASSERT_EQ(mult[k].size(), ref.multipliers[k].size());
        for (std::size_t t = 0; t < mult[k].size(); ++t) EXPECT_NEAR(mult[k][t], ref.multipliers[k][t], 1e-8);
      }
      // a dropped row: L row 0, D = 1, L(k, i) = +0 below it; and the diagonal sweep uses D = 1
      for (int i : dropped) {
        EXPECT_EQ(a.at(i, i), 1.0);
        for (int j = first[i]; j < i; ++j) EXPECT_EQ(a.at(i, j), 0.0);
        for (int k = i + 1; k < n; ++k)
          if (a.inEnvelope(k, i)) {
            EXPECT_FALSE(std::signbit(a.at(k, i))) << "L(" << k << ", " << i << ")";
          }
      }
      std::vector<double> y(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) y[i] = 2.0 + i;
      a.diagonalSolve(y.data());
      for (int i = 0; i < n; ++i) EXPECT_NEAR(y[i], (2.0 + i) / a.at(i, i), 1e-15 * std::abs(y[i]));
      drops += static_cast<int>(dropped.size());
      ++cases;
    }
  }
  EXPECT_GE(cases, 100);
  EXPECT_GE(drops, 50);
}

// A failing pivot in the first, second or third row of a block: the code and the row it is
// made to have, with the same status as the reference's (and the smallest ratio before it).
TEST(Skyline, FailingPivotsInsideBlocksAreReportedAtTheirRow) {
  using Code = FactorStatus::Code;
  std::mt19937_64 rng(31337);
  int checked[4] = {0, 0, 0, 0}, copies = 0, in_block = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 2 + static_cast<int>(rng() % 30);
    const std::vector<int> first = blockEnvelope(rng, n, 1 + static_cast<int>(rng() % 6));
    Case c = caseOn(rng, first);
    const int bad = static_cast<int>(rng() % n);
    const int kind = trial % 4;
    in_block += bad > 0 && first[bad] == first[bad - 1];
    const Reference good = referenceLdlt(c.dense, first, 1e-13, false);
    ASSERT_TRUE(good.st.ok());
    const double abb = c.dense[bad * n + bad];
    // the pivot of row bad is D = A_bb - s, where s does not depend on A_bb: A_bb - 3 D gives -2 D
    const double shift = good.d[bad];
    Code expected = Code::not_finite;
    if (kind == 0) {
      c.dense[bad * n + bad] -= 3.0 * shift;
      expected = Code::not_positive;
    }
    if (kind == 1) {
      expected = Code::zero_pivot;
      if (bad > 0 && first[bad] == first[bad - 1]) {
        // row bad a copy of row bad - 1 (same envelope): singular, the pivot 0 up to round-off
        for (int j = first[bad]; j < bad - 1; ++j) c.dense[bad * n + j] = c.dense[j * n + bad] = c.dense[(bad - 1) * n + j];
        c.dense[bad * n + bad - 1] = c.dense[(bad - 1) * n + bad] = c.dense[(bad - 1) * n + bad - 1];
        c.dense[bad * n + bad] = c.dense[(bad - 1) * n + bad - 1];
        ++copies;
      } else {
        // a zero row: pivot 0 exactly
        for (int j = 0; j < n; ++j) c.dense[bad * n + j] = c.dense[j * n + bad] = 0.0;
      }
    }
    if (kind == 2) c.dense[bad * n + bad] = std::numeric_limits<double>::infinity();
    if (kind == 3) {  // NaN off the diagonal (in the envelope) or on it
      const int j = first[bad] + static_cast<int>(rng() % (bad - first[bad] + 1));
      c.dense[bad * n + j] = c.dense[j * n + bad] = std::nan("");
    }
    SkylineMatrix a = load(c);
    const FactorStatus st = a.factorize();
    const Reference ref = referenceLdlt(c.dense, first, 1e-13, false);
    EXPECT_EQ(ref.st.code, expected) << "trial " << trial;  // (the test's own construction)
    EXPECT_EQ(ref.st.pivot, bad) << "trial " << trial;
    EXPECT_EQ(st.code, expected) << "trial " << trial << ": " << st.message();
    EXPECT_EQ(st.pivot, bad) << "trial " << trial;
    EXPECT_EQ(st.min_row, ref.st.min_row) << "trial " << trial;
    EXPECT_FALSE(a.factorized());
    if (st.code == Code::zero_pivot) {
      EXPECT_EQ(st.min_row, bad);
      EXPECT_EQ(st.min_ratio, 0.0);
      EXPECT_LE(std::abs(st.value), 1e-13 * std::max(1.0, std::abs(abb)));
    } else {
      EXPECT_NEAR(st.min_ratio, ref.st.min_ratio, 1e-13) << "trial " << trial;
    }
    if (st.code == Code::not_positive) {
      EXPECT_NEAR(st.value, ref.st.value, 1e-12 * std::abs(abb)) << "trial " << trial;
      EXPECT_NEAR(st.value, -2.0 * shift, 1e-12 * std::abs(abb)) << "trial " << trial;
    }
    if (st.code == expected && st.pivot == bad) ++checked[static_cast<int>(st.code)];
  }
  EXPECT_EQ(checked[1], 100);  // zero_pivot
  EXPECT_EQ(checked[2], 100);  // not_positive
  EXPECT_EQ(checked[3], 200);  // not_finite
  EXPECT_GT(copies, 30);
  EXPECT_GT(in_block, 150);    // failures in the second or third row of a block, not only the first
}

}  // namespace
