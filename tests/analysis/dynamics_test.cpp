// Whole simulations: closed-form pendulum period, conservation of energy, constraint
// residuals at every report, and the two solvers along the same trajectory.
#include "analysis/simulation.hpp"
#include "io/model_io.hpp"
#include "reference/joint_angle_chain.hpp"
#include "test_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace {

using namespace skymbd;

struct Trajectory {
  std::vector<double> t;
  std::vector<std::vector<double>> q, qd, qdd;
  SimulationResult result;
};

Trajectory simulateWith(const Model& m, const char* solver_name, const SimulationOptions& o) {
  const System sys(m);
  auto solver = makeLinearSolver(solver_name);
  solver->analyze(sys);
  Simulation sim(sys, *solver, o);
  Trajectory tr;
  const int nq = sys.nq();
  tr.result = sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double*) {
    tr.t.push_back(t);
    tr.q.emplace_back(q, q + nq);
    tr.qd.emplace_back(qd, qd + nq);
    tr.qdd.emplace_back(qdd, qdd + nq);
    return true;
  });
  return tr;
}

Trajectory simulate(const Model& m, const char* solver_name, double tol, double t_end, double report_step,
                    double nr_tol = -1.0) {
  SimulationOptions o;
  o.tol = tol;
  o.nr_tol = nr_tol > 0 ? nr_tol : tol;
  o.t_end = t_end;
  o.report_step = report_step;
  return simulateWith(m, solver_name, o);
}

Model pendulum(double amplitude) {
  // one rod L = 1, m = 1 pinned at its end, released at rest `amplitude` from hanging
  Model m;
  m.name = "pendulum";
  const double phi = -std::numbers::pi / 2 + amplitude;
  m.bodies = {fixtures::rod("rod", 1.0, {0.5 * std::cos(phi), 0.5 * std::sin(phi)}, phi)};
  m.bodies[0].mass = 1.0;
  m.bodies[0].inertia = 1.0 / 12.0;
  m.joints = {fixtures::joint("pin", JointType::revolute, kGround, {0, 0}, 0, {-0.5, 0})};
  return m;
}

// Jacobi's sn(u, k) by the descending Landen transformation (the arithmetic-geometric mean,
// Abramowitz & Stegun 16.4): a_0 = 1, b_0 = sqrt(1 - k^2), c_0 = k down to c_N ~ 0, then
// phi_N = 2^N a_N u and phi_{n-1} = (phi_n + asin(c_n / a_n sin phi_n)) / 2; sn = sin phi_0.
double jacobiSn(double u, double k) {
  double a[32], c[32];
  a[0] = 1.0;
  c[0] = k;
  double b = std::sqrt(1.0 - k * k);
  int n = 0;
  while (std::abs(c[n]) > 1e-17 && n < 31) {
    a[n + 1] = 0.5 * (a[n] + b);
    c[n + 1] = 0.5 * (a[n] - b);
    b = std::sqrt(a[n] * b);
    ++n;
  }
  double phi = std::ldexp(a[n] * u, n);
  for (int m = n; m > 0; --m) phi = 0.5 * (phi + std::asin(c[m] / a[m] * std::sin(phi)));
  return std::sin(phi);
}

// The pendulum() model's angle from hanging, released at rest at theta0: with k = sin(theta0 / 2)
// and omega = sqrt(m g l / (J + m l^2)) about the pin (m = 1, l = 0.5, J = 1/12, g = 9.81),
// theta(t) = 2 asin(k sn(K(k) - omega t, k)).
double pendulumAngle(double theta0, double t) {
  const double k = std::sin(0.5 * theta0);
  const double omega = std::sqrt(1.0 * 9.81 * 0.5 / (1.0 / 12.0 + 1.0 * 0.5 * 0.5));
  return 2.0 * std::asin(k * jacobiSn(std::comp_ellint_1(k) - omega * t, k));
}

struct IntegratorCase {
  const char* method;
  ErrorNorm norm;
  int order;
  bool fixed;  ///< a fixed step (rk4 needs one)
};
void PrintTo(const IntegratorCase& c, std::ostream* os) {
  *os << c.method << "/" << (c.fixed ? "fixed" : errorNormName(c.norm));
}
std::string caseName(const IntegratorCase& c) { return std::string(c.method) + "_" + (c.fixed ? "fixed" : errorNormName(c.norm)); }

constexpr IntegratorCase kIntegratorCases[] = {
    {"rkf45", ErrorNorm::paper, 5, false}, {"rkf45", ErrorNorm::rms, 5, false}, {"dopri5", ErrorNorm::paper, 5, false},
    {"dopri5", ErrorNorm::rms, 5, false},  {"tsit5", ErrorNorm::rms, 5, false},  {"tsit5", ErrorNorm::paper, 5, true},
    {"bs32", ErrorNorm::paper, 3, false},  {"bs32", ErrorNorm::rms, 3, false},
    {"rkf45", ErrorNorm::paper, 5, true},  {"dopri5", ErrorNorm::paper, 5, true}, {"bs32", ErrorNorm::paper, 3, true},
    {"rk4", ErrorNorm::paper, 4, true},    {"genalpha", ErrorNorm::rms, 2, false}, {"genalpha", ErrorNorm::paper, 2, true},
    {"bdf", ErrorNorm::rms, 5, false}};

class EveryIntegrator : public ::testing::TestWithParam<IntegratorCase> {};

TEST(Simulation, JacobiSnIsTheClosedForm) {
  // sn(K) = 1, sn(0) = 0, sn -> sin for k -> 0, sn -> tanh for k -> 1; and the pendulum's closed
  // form keeps its energy: theta'^2 = 4 omega^2 (k^2 - sin^2(theta/2)), theta' by central
  // differences (error ~1e-9 here)
  for (double k : {0.1, 0.5, 0.949, 0.999}) {
    EXPECT_NEAR(jacobiSn(std::comp_ellint_1(k), k), 1.0, 1e-14) << k;
    EXPECT_NEAR(jacobiSn(0.0, k), 0.0, 1e-15) << k;
  }
  EXPECT_NEAR(jacobiSn(0.7, 1e-9), std::sin(0.7), 1e-15);
  EXPECT_NEAR(jacobiSn(0.7, 1.0 - 1e-15), std::tanh(0.7), 1e-7);
  const double theta0 = 2.5, omega = std::sqrt(9.81 * 0.5 * 3.0), kk = std::sin(1.25);
  for (double t : {0.1, 0.37, 0.8, 1.3}) {
    const double d = 1e-5;
    const double th = pendulumAngle(theta0, t);
    const double w = (pendulumAngle(theta0, t + d) - pendulumAngle(theta0, t - d)) / (2 * d);
    EXPECT_NEAR(w * w, 4 * omega * omega * (kk * kk - std::pow(std::sin(0.5 * th), 2)), 1e-6) << t;
  }
}

// The pendulum at amplitude 2.5 rad (143 degrees; its period is 1.64 times the small-amplitude
// one): skymbd's angle against the closed form, the largest error over the reports of [0, 1] s
// (at t = 1 s itself dopri5's error changes sign as h halves: 1.4e-9, 4.6e-12, 7.9e-13).
// Measured, fixed steps h = 0.01, 0.005, 0.0025 (observed orders): rkf45 2.5e-9 .. 2.5e-12 (5.00,
// 5.00), dopri5 1.4e-10 .. 1.1e-13 (5.21, 5.13), bs32 2.6e-5 .. 4.1e-7 (2.98, 2.99), rk4 1.9e-7 ..
// 7.4e-10 (4.00, 4.00); at h = 0.02 dopri5 is not yet asymptotic (5.39). Adaptive at tol 1e-10:
// rkf45 1.8e-13 (paper) 2.0e-10 (rms), dopri5 1.2e-13, 1.2e-10, bs32 7.0e-12, 2.3e-10.
TEST_P(EveryIntegrator, LargeAmplitudePendulumIsTheClosedForm) {
  const IntegratorCase c = GetParam();
  const double theta0 = 2.5;
  const Model m = pendulum(theta0);
  auto error = [&](const SimulationOptions& o) {
    const Trajectory tr = simulateWith(m, "proposed", o);
    EXPECT_TRUE(tr.result.ok) << tr.result.error;
    EXPECT_EQ(tr.t.size(), 51u);
    if (!tr.result.ok || tr.t.size() != 51u) return 1.0;
    double e = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k)
      e = std::max(e, std::abs(tr.q[k][2] + std::numbers::pi / 2 - pendulumAngle(theta0, tr.t[k])));
    return e;
  };
  SimulationOptions o;
  o.integrator = c.method;
  o.error_norm = c.norm;
  o.t_end = 1.0;
  o.report_step = 0.02;
  o.nr_tol = 1e-13;
  if (c.fixed) {
    double e[3];
    for (int k = 0; k < 3; ++k) {
      o.fixed_step = 0.01 / (1 << k);
      e[k] = error(o);
    }
    const double p1 = std::log2(e[0] / e[1]), p2 = std::log2(e[1] / e[2]);
    std::printf("pendulum %s fixed: errors %.3g %.3g %.3g, orders %.3f %.3f\n", c.method, e[0], e[1], e[2], p1, p2);
    EXPECT_NEAR(p1, c.order, 0.3);
    EXPECT_NEAR(p2, c.order, 0.3);
    EXPECT_GT(e[2], 1e-14) << "rounding, not truncation";
  } else {
    o.tol = 1e-10;
    const double e = error(o);
    std::printf("pendulum %s %s tol 1e-10: error %.3g\n", c.method, errorNormName(c.norm), e);
    // the implicit methods are of low order with looser error estimates: genalpha (second
    // order, its error estimate on q only) measured 8.5e-7, bdf 2.0e-8
    const std::string name = c.method;
    EXPECT_LT(e, name == "genalpha" ? 5e-6 : name == "bdf" ? 2e-7 : 1e-8);
  }
}

// A free body under gravity, thrown with velocity and spin: its centre follows the parabola and
// its angle grows linearly, which every Runge-Kutta method of order 2 or more integrates exactly,
// and generalized-alpha too (its update is exact for a constant acceleration). Measured: at most
// 7e-15 adaptive (3-4 steps), 8.5e-14 in 200 fixed steps of 10 ms. BDF starts at order 1
// (backward Euler), which is not exact for a parabola: it is held to the tolerance 1e-6 (measured
// 9.1e-6 at the velocities, within 10 atol).
TEST_P(EveryIntegrator, FreeBodyFollowsTheParabolaExactly) {
  const IntegratorCase c = GetParam();
  Model m;
  m.name = "thrown";
  m.bodies = {fixtures::rod("stone", 0.4, {0.3, 1.0}, 0.2)};
  m.bodies[0].velocity = Vec2(2.0, 5.0);
  m.bodies[0].angular_velocity = 3.0;
  SimulationOptions o;
  o.integrator = c.method;
  o.error_norm = c.norm;
  o.tol = 1e-6;
  o.t_end = 2.0;
  o.report_step = 0.05;
  if (c.fixed) o.fixed_step = 0.01;
  const Trajectory tr = simulateWith(m, "proposed", o);
  ASSERT_TRUE(tr.result.ok) << tr.result.error;
  ASSERT_EQ(tr.t.size(), 41u);
  double err = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    const double ex[3] = {0.3 + 2.0 * t, 1.0 + 5.0 * t - 0.5 * 9.81 * t * t, 0.2 + 3.0 * t};
    const double exd[3] = {2.0, 5.0 - 9.81 * t, 3.0};
    for (int i = 0; i < 3; ++i) {
      err = std::max(err, std::abs(tr.q[k][i] - ex[i]));
      err = std::max(err, std::abs(tr.qd[k][i] - exd[i]));
    }
    EXPECT_NEAR(tr.qdd[k][1], -9.81, 1e-12);
  }
  std::printf("free body %s: max error %.3g over %ld steps\n", caseName(c).c_str(), err, tr.result.stats.steps);
  EXPECT_LT(err, std::string(c.method) == "bdf" ? 1e-4 : 1e-12);
}

// The closed checks of BothSolvers.Chain7AndFourbarConserveEnergyAndStayOnTheManifold with each
// integrator at a tight tolerance: 1e-10, but 1e-6 for bs32 with the paper norm, whose error per
// unit step of a 2nd-order estimate takes steps ~ tol^(1/2) (at 1e-10 chain7 runs past 1e7 steps;
// at 1e-6 it takes 140 000 and keeps the energy to 2e-11); fixed steps of 1 ms (rkf45, dopri5),
// 0.5 ms (rk4) and 0.1 ms (bs32). Measured energy change / kmax, chain7 and fourbar: rkf45
// 2.1e-14, 1.8e-12 (paper) 9.9e-10, 3.8e-9 (rms); dopri5 2.4e-14, 2.0e-13, 8.2e-11, 6.2e-10; bs32
// rms 2.3e-10, 2.5e-10; fixed rkf45 3.2e-9, 2.5e-12, dopri5 1.3e-10, 1.0e-13, rk4 (1 ms: 2.0e-8,
// 1.9e-10), bs32 (1 ms: 5.7e-6, 2.4e-7). Residuals at most 1.6e-15 and 3.6e-15. genalpha
// dissipates by design (second order; rho_inf = 0.7 damps the high frequencies, and the low ones
// a little): measured 5.8e-7, 1.7e-6 adaptive and 5.3e-5, 5.3e-5 with fixed steps of 1 ms,
// bounded at 6-10 times that; bdf (measured below 1e-7) keeps the common bound.
TEST_P(EveryIntegrator, Chain7AndFourbarConserveEnergyAndStayOnTheManifold) {
  const IntegratorCase c = GetParam();
  const bool bs32 = std::string(c.method) == "bs32";
  for (const Model& m : {io::makeChain(7), io::makeFourbar()}) {
    const double tol = 1e-10;
    SimulationOptions o;
    o.integrator = c.method;
    o.error_norm = c.norm;
    o.tol = bs32 && c.norm == ErrorNorm::paper ? 1e-6 : tol;
    o.nr_tol = tol;
    o.t_end = 5.0;
    o.report_step = m.settings.report_step;
    if (c.fixed) o.fixed_step = bs32 ? 1e-4 : std::string(c.method) == "rk4" ? 5e-4 : 1e-3;
    const Trajectory tr = simulateWith(m, "proposed", o);
    ASSERT_TRUE(tr.result.ok) << tr.result.error;
    EXPECT_EQ(tr.t.size(), m.name == "fourbar" ? 251u : 101u);
    const System sys(m);
    double kmax = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) kmax = std::max(kmax, sys.kineticEnergy(tr.qd[k].data()));
    std::printf("%s %s: energy %.3g, residuals %.3g %.3g, %ld steps, %.2f s\n", m.name.c_str(), caseName(c).c_str(),
                tr.result.max_energy_change / kmax, tr.result.max_position_residual, tr.result.max_velocity_residual,
                tr.result.stats.steps, tr.result.wall_seconds);
    const bool genalpha = std::string(c.method) == "genalpha";
    EXPECT_LT(tr.result.max_energy_change / kmax, genalpha ? (c.fixed ? 5e-4 : 1e-5) : 1e-7) << m.name;
    EXPECT_LE(tr.result.max_position_residual, tol) << m.name;
    EXPECT_LE(tr.result.max_velocity_residual, 1e-9) << m.name;
  }
}
// bdf at tight tolerances with the default NR tolerance (1e-3): the projection is held to a
// hundredth of bdf's tolerances, as CVODE's error test sees its corrections (before, the fourbar
// at rtol 1e-9 stopped at t = 1.19 s with h = 1e-14, CV_ERR_FAILURE)
TEST(Simulation, BdfAtTightTolerancesWithTheDefaultNrTol) {
  for (const Model& m : {io::makeFourbar(), io::makeChain(7)}) {
    SCOPED_TRACE(m.name);
    System sys(m);
    auto solver = makeLinearSolver("proposed");
    solver->analyze(sys);
    SimulationOptions o;
    o.t_end = 2.0;
    o.report_step = 0.05;
    o.integrator = "bdf";
    o.error_norm = ErrorNorm::rms;
    o.tol = 1e-9;
    Simulation sim(sys, *solver, o);
    const SimulationResult r = sim.run([](double, const double*, const double*, const double*, const double*) { return true; });
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_LT(r.max_position_residual, 1e-11);
  }
}

// Projection "violated" (Simbody's default): the position analysis corrects q only where |Phi|
// exceeds nr_tol, the velocity analysis runs after every step. At nr_tol 1e-6 nothing is
// corrected (the drift stays below it: 4e-10 ... 5e-9 measured) and the factorisations fall to
// those of the stages; at 1e-10 the drift is corrected where it passes that; either way |Phi|
// stays within nr_tol, the velocity constraints hold to rounding and the motion is the
// every-step run's
TEST(Simulation, ProjectionWhereViolatedKeepsPhiWithinItsTolerance) {
  Settings st;
  st.projection = "violated";
  EXPECT_FALSE(SimulationOptions::fromSettings(st).project_every_step);
  st.projection = "always";
  EXPECT_TRUE(SimulationOptions::fromSettings(st).project_every_step);
  for (const Model& m : {io::makeChain(7), io::makeFourbar(), fixtures::sliderCrank()}) {
    SCOPED_TRACE(m.name);
    struct Run {
      SimulationResult result;
      std::vector<std::vector<double>> rows;
      std::uint64_t factorisations = 0;
    };
    auto run = [&](bool every, double nr_tol) {
      System sys(m);
      auto solver = makeLinearSolver("proposed");
      solver->analyze(sys);
      SimulationOptions o;
      o.t_end = 2.0;
      o.report_step = 0.1;
      o.integrator = "tsit5";
      o.error_norm = ErrorNorm::rms;
      o.tol = 1e-8;
      o.nr_tol = nr_tol;
      o.project_every_step = every;
      Simulation sim(sys, *solver, o);
      Run r;
      const std::uint64_t rev0 = solver->revision();
      r.result = sim.run([&](double, const double* q, const double* qd, const double*, const double*) {
        std::vector<double> v(q, q + sys.nq());
        v.insert(v.end(), qd, qd + sys.nv());
        r.rows.push_back(v);
        return true;
      });
      r.factorisations = solver->revision() - rev0;
      EXPECT_TRUE(r.result.ok) << r.result.error;
      return r;
    };
    auto difference = [](const Run& a, const Run& b) {
      EXPECT_EQ(a.rows.size(), b.rows.size());
      double d = 0.0;
      for (std::size_t i = 0; i < std::min(a.rows.size(), b.rows.size()); ++i)
        for (std::size_t k = 0; k < a.rows[i].size(); ++k) d = std::max(d, std::abs(a.rows[i][k] - b.rows[i][k]));
      return d;
    };
    const Run every = run(true, 1e-6), loose = run(false, 1e-6), every10 = run(true, 1e-10), tight = run(false, 1e-10);
    EXPECT_LT(every.result.max_position_residual, 1e-12);
    EXPECT_GT(loose.result.max_position_residual, 1e-12);  // it drifted: nothing corrected below 1e-6
    EXPECT_LE(tight.result.max_position_residual, 1e-10);
    EXPECT_GT(tight.result.max_position_residual, 1e-13);
    EXPECT_LT(loose.result.max_velocity_residual, 1e-12);
    EXPECT_LT(tight.result.max_velocity_residual, 1e-12);
    // the stages' factorisations and one per step for the velocities (rkf45-like methods would
    // need one more), against two more per step and iteration projected every step
    const long steps = every.result.stats.steps;
    EXPECT_EQ(loose.result.stats.steps, steps);
    EXPECT_LE(loose.factorisations + static_cast<std::uint64_t>(steps) / 2, every.factorisations);
    EXPECT_LT(tight.factorisations, every10.factorisations);
    const double d = difference(every, loose), dt = difference(every10, tight);
    std::printf("%s: projection where violated: nr_tol 1e-6: max |Phi| %.2e, %.2e from every step, %llu against %llu "
                "factorisations; 1e-10: %.2e, %.2e, %llu against %llu\n",
                m.name.c_str(), loose.result.max_position_residual, d,
                static_cast<unsigned long long>(loose.factorisations), static_cast<unsigned long long>(every.factorisations),
                tight.result.max_position_residual, dt, static_cast<unsigned long long>(tight.factorisations),
                static_cast<unsigned long long>(every10.factorisations));
    EXPECT_LT(d, 1e-6);
    EXPECT_LT(dt, 2e-7);
  }
}


// A real-time loop: start(), then advance(h) again and again, against run() with fixed_step = h
// at the report times (every 0.05 s to 1 s, h = 5 ms).
TEST(Simulation, AdvanceIsTheFixedStepRun) {
  // advance(h) from start() is run() with fixed_step = h: the same steps (FSAL methods reuse
  // their last stage in both), the same states to rounding (measured <= 1e-14)
  const double h = 0.005;
  for (const char* method : {"rkf45", "dopri5", "tsit5", "bs32", "rk4", "genalpha"})
    for (const Model& m : {io::makeChain(7), io::makeFourbar(), fixtures::sliderCrank()}) {
      SimulationOptions o;
      o.integrator = method;
      o.fixed_step = h;
      o.nr_tol = 1e-10;
      o.t_end = 1.0;
      o.report_step = 0.05;
      const Trajectory tr = simulateWith(m, "proposed", o);
      ASSERT_TRUE(tr.result.ok) << tr.result.error;
      ASSERT_EQ(tr.t.size(), 21u);
      const System sys(m);
      const int nq = sys.nq();
      auto solver = makeLinearSolver("proposed");
      solver->analyze(sys);
      SimulationOptions ro = o;
      ro.fixed_step = 0.0;  // advance()'s h is its own
      Simulation sim(sys, *solver, ro);
      sim.start();
      double d_run = 0.0;
      auto rel = [](double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); };
      for (int k = 0; k <= 200; ++k) {
        if (k % 10 == 0) {
          const std::size_t r = static_cast<std::size_t>(k / 10);
          EXPECT_NEAR(sim.time(), tr.t[r], 1e-12);
          for (int i = 0; i < nq; ++i) d_run = std::max({d_run, rel(sim.q()[i], tr.q[r][i]), rel(sim.qd()[i], tr.qd[r][i])});
        }
        if (k < 200) {
          ASSERT_EQ(sim.advance(h), StepStatus::ok) << sim.lastError();
        }
      }
      EXPECT_LE(d_run, 1e-12) << method << " " << m.name;
      const std::string name = method;
      EXPECT_EQ(sim.stepStats().steps, 200) << m.name;
      // evaluations per step: the stages less the reused one
      const int per_step = name == "bs32" ? 3 : name == "rk4" ? 4 : name == "genalpha" ? 1 : 6;
      EXPECT_GE(sim.stepStats().rhs_evals, 200 * per_step) << m.name;
    }
}

INSTANTIATE_TEST_SUITE_P(integrator, EveryIntegrator, ::testing::ValuesIn(kIntegratorCases),
                         [](const auto& info) { return caseName(info.param); });

class BothSolvers : public ::testing::TestWithParam<const char*> {};

TEST_P(BothSolvers, PendulumSmallAmplitudePeriodIsTheClosedForm) {
  const double amp = 1e-3;
  const Trajectory tr = simulate(pendulum(amp), GetParam(), 1e-10, 5.0, 0.01);
  ASSERT_TRUE(tr.result.ok) << tr.result.error;
  // upward crossings of phi = -pi/2, located by cubic Hermite interpolation on (phi, w)
  std::vector<double> crossings;
  for (std::size_t k = 1; k < tr.t.size(); ++k) {
    const double f0 = tr.q[k - 1][2] + std::numbers::pi / 2, f1 = tr.q[k][2] + std::numbers::pi / 2;
    if (!(f0 < 0 && f1 >= 0)) continue;
    const double h = tr.t[k] - tr.t[k - 1], d0 = tr.qd[k - 1][2] * h, d1 = tr.qd[k][2] * h;
    double s = f0 / (f0 - f1);
    for (int it = 0; it < 30; ++it) {  // Newton on the Hermite cubic
      const double s2 = s * s, s3 = s2 * s;
      const double p = (2 * s3 - 3 * s2 + 1) * f0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * f1 + (s3 - s2) * d1;
      const double dp = (6 * s2 - 6 * s) * f0 + (3 * s2 - 4 * s + 1) * d0 + (-6 * s2 + 6 * s) * f1 + (3 * s2 - 2 * s) * d1;
      s -= p / dp;
    }
    crossings.push_back(tr.t[k - 1] + s * h);
  }
  ASSERT_GE(crossings.size(), 2u);
  const double period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  const double expected = testref::pendulumSmallAmplitudePeriod(1.0, 1.0 / 12.0, 0.5, 9.81);
  // the amplitude correction (1 + amp^2 / 16) is 6e-8
  EXPECT_NEAR(period / expected, 1.0, 1e-6) << "period " << period << " expected " << expected;
}

TEST_P(BothSolvers, PendulumConservesEnergyAtTightTolerance) {
  const Trajectory tr = simulate(pendulum(2.5), GetParam(), 1e-10, 5.0, 0.05);
  ASSERT_TRUE(tr.result.ok) << tr.result.error;
  // scale: the potential energy swing m g L
  EXPECT_LT(tr.result.max_energy_change / (1.0 * 9.81 * 1.0), 1e-8);
}

TEST_P(BothSolvers, Chain7AndFourbarConserveEnergyAndStayOnTheManifold) {
  for (const Model& m : {io::makeChain(7), io::makeFourbar()}) {
    const double tol = 1e-10;
    const Trajectory tr = simulate(m, GetParam(), tol, 5.0, m.settings.report_step);
    ASSERT_TRUE(tr.result.ok) << tr.result.error;
    EXPECT_EQ(tr.t.size(), m.name == "fourbar" ? 251u : 101u);
    // energy scale: the largest kinetic energy along the run
    const System sys(m);
    double kmax = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) kmax = std::max(kmax, sys.kineticEnergy(tr.qd[k].data()));
    EXPECT_LT(tr.result.max_energy_change / kmax, 1e-7) << m.name;
    EXPECT_LE(tr.result.max_position_residual, tol) << m.name;
    EXPECT_LE(tr.result.max_velocity_residual, 1e-9) << m.name;
  }
}

TEST(Solvers, ProposedAndConventionalAgreeAlongTheTrajectoryForOneSecond) {
  for (const Model& m : {io::makeChain(7), io::makeFourbar(), fixtures::sliderCrank()}) {
    const Trajectory a = simulate(m, "proposed", 1e-10, 1.0, 0.05);
    const Trajectory b = simulate(m, "conventional", 1e-10, 1.0, 0.05);
    ASSERT_TRUE(a.result.ok && b.result.ok);
    ASSERT_EQ(a.t.size(), b.t.size());
    double dq = 0.0, dv = 0.0, da = 0.0, sa = 0.0;
    for (std::size_t k = 0; k < a.t.size(); ++k)
      for (std::size_t i = 0; i < a.q[k].size(); ++i) {
        dq = std::max(dq, std::abs(a.q[k][i] - b.q[k][i]));
        dv = std::max(dv, std::abs(a.qd[k][i] - b.qd[k][i]));
        da = std::max(da, std::abs(a.qdd[k][i] - b.qdd[k][i]));
        sa = std::max(sa, std::abs(b.qdd[k][i]));
      }
    EXPECT_LT(dq, 1e-8) << m.name;
    EXPECT_LT(dv, 1e-8) << m.name;
    EXPECT_LT(da, 1e-8 * std::max(1.0, sa)) << m.name;
  }
}

// Constant loads in global axes and torques have potentials (-F . r_P, -tau phi): with them the
// energy stays constant; a force in body axes does work that energy() leaves out.
TEST(Simulation, PendulumWithConstantLoadsConservesEnergyWithTheirPotentials) {
  Model m = pendulum(1.0);
  Load f;
  f.name = "push";
  f.body = 0;
  f.point = Vec2(0.5, 0.1);
  f.force_x = TimeFunction(3.0);
  f.force_y = TimeFunction(1.5);
  m.loads.push_back(f);
  Load t;
  t.name = "motor";
  t.type = LoadType::torque;
  t.body = 0;
  t.torque = TimeFunction(-2.0);  // against the push: the pendulum swings instead of running away
  m.loads.push_back(t);
  const System sys(m);
  EXPECT_FALSE(sys.hasUncountedWork());
  const Trajectory tr = simulate(m, "proposed", 1e-10, 5.0, 0.05);
  ASSERT_TRUE(tr.result.ok) << tr.result.error;
  double kmax = 0.0;
  for (const auto& v : tr.qd) kmax = std::max(kmax, sys.kineticEnergy(v.data()));
  ASSERT_GT(kmax, 1.0) << "the loads must move it";
  EXPECT_LT(tr.result.max_energy_change / kmax, 1e-8);

  // the same push in body axes: no potential, and the energy is seen to change
  m.loads[0].body_frame = true;
  const System follower(m);
  EXPECT_TRUE(follower.hasUncountedWork());
  const Trajectory tf = simulate(m, "proposed", 1e-8, 2.0, 0.05);
  ASSERT_TRUE(tf.result.ok) << tf.result.error;
  EXPECT_GT(tf.result.max_energy_change, 1e-3);
}

TEST(Simulation, SliderCrankConservesEnergyWithTranslationalJoint) {
  const Trajectory tr = simulate(fixtures::sliderCrank(), "proposed", 1e-10, 5.0, 0.05);
  ASSERT_TRUE(tr.result.ok) << tr.result.error;
  EXPECT_LT(tr.result.max_energy_change, 1e-7 * std::max(1.0, std::abs(tr.result.energy_initial)));
  // the slider stays on its line without turning
  for (const auto& q : tr.q) {
    EXPECT_NEAR(q[3 * 2 + 1], 0.0, 1e-10);
    EXPECT_NEAR(q[3 * 2 + 2], 0.0, 1e-10);
  }
}

TEST(Simulation, ReportTimesAreExactAndIncludeTheEnd) {
  const Trajectory tr = simulate(io::makeChain(3), "proposed", 1e-6, 1.0, 0.3);
  ASSERT_TRUE(tr.result.ok);
  ASSERT_EQ(tr.t.size(), 5u);  // 0, 0.3, 0.6, 0.9 and the end 1.0
  EXPECT_DOUBLE_EQ(tr.t[1], 0.3);
  EXPECT_DOUBLE_EQ(tr.t.back(), 1.0);
}

TEST(Simulation, ReportStepDoesNotChangeTheSolution) {
  // the same run reported every 0.05 s and every 0.5 s agrees at the common times
  const Trajectory fine = simulate(io::makeChain(5), "proposed", 1e-9, 2.0, 0.05);
  const Trajectory coarse = simulate(io::makeChain(5), "proposed", 1e-9, 2.0, 0.5);
  ASSERT_TRUE(fine.result.ok && coarse.result.ok);
  EXPECT_EQ(fine.result.stats.steps, coarse.result.stats.steps);
  for (std::size_t k = 0; k < coarse.t.size(); ++k)
    for (std::size_t i = 0; i < coarse.q[k].size(); ++i) EXPECT_NEAR(coarse.q[k][i], fine.q[10 * k][i], 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Both, BothSolvers, ::testing::Values("proposed", "conventional"));

}  // namespace
