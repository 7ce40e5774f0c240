// The engine's accelerations against a joint-angle (minimal-coordinate) chain model written in
// tests/reference/joint_angle_chain.hpp, which shares no code with the engine.
#include "analysis/analysis.hpp"
#include "io/model_io.hpp"
#include "reference/joint_angle_chain.hpp"

#include <gtest/gtest.h>

#include <random>

namespace {

using namespace skymbd;

class BothSolvers : public ::testing::TestWithParam<const char*> {};

TEST_P(BothSolvers, AccelerationsEqualTheJointAngleModelAtRandomStates) {
  std::mt19937_64 rng(424242);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-4.0, 4.0);
  int checked = 0;
  for (int n : {1, 2, 3, 7, 16, 33}) {
    const System sys(io::makeChain(n));
    auto solver = makeLinearSolver(GetParam());
    solver->analyze(sys);
    Analyzer an(sys, *solver);
    std::vector<double> qdd(static_cast<std::size_t>(sys.nq()));
    for (int trial = 0; trial < 10; ++trial) {
      std::vector<double> phi(n), w(n);
      for (int i = 0; i < n; ++i) phi[i] = angle(rng), w[i] = rate(rng);
      const testref::ChainState s = testref::chainStateFromAngles(n, 1.0, phi, w);
      std::vector<double> q(3 * n), qd(3 * n);
      for (int i = 0; i < n; ++i) {
        q[3 * i] = s.x[i], q[3 * i + 1] = s.y[i], q[3 * i + 2] = s.phi[i];
        qd[3 * i] = s.vx[i], qd[3 * i + 1] = s.vy[i], qd[3 * i + 2] = s.w[i];
      }
      ASSERT_TRUE(an.acceleration(0.0, q.data(), qd.data(), qdd.data(), nullptr).ok());
      const testref::ChainAccel ref = testref::jointAngleChainAccelerations(n, 1.0, 1.0, 9.81, phi, w);
      double scale = 1.0;
      for (int i = 0; i < n; ++i) scale = std::max({scale, std::abs(ref.ax[i]), std::abs(ref.ay[i]), std::abs(ref.alpha[i])});
      for (int i = 0; i < n; ++i) {
        EXPECT_NEAR(qdd[3 * i], ref.ax[i], 1e-10 * scale) << "N=" << n << " link " << i;
        EXPECT_NEAR(qdd[3 * i + 1], ref.ay[i], 1e-10 * scale) << "N=" << n << " link " << i;
        EXPECT_NEAR(qdd[3 * i + 2], ref.alpha[i], 1e-10 * scale) << "N=" << n << " link " << i;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 60);
}

INSTANTIATE_TEST_SUITE_P(Both, BothSolvers, ::testing::Values("proposed", "conventional"));

}  // namespace
