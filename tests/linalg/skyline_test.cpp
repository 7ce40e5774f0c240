// Skyline LDL^T against a dense LDL^T written here, on random SPD matrices of many envelopes.
#include "linalg/skyline.hpp"

#include <gtest/gtest.h>

#include <cmath>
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
        for (int i = 0; i < n; ++i) EXPECT_NEAR(z[i], ref[i], 1e-12) << "n=" << n << " from=" << from;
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

}  // namespace
