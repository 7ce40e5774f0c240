// The integrators of src/integrate as pure ODE solvers, against closed-form solutions: the order
// of every method in fixed steps, the error control of the adaptive ones in both norms, the
// continuous extensions, report times that leave the step sequence alone, rejected steps, failed
// right-hand sides and projections, FSAL reuse and Integrator::step. No multibody code: each
// Integrable is written here.
//
// The figures quoted in the comments were measured on this code (Release, x86-64); the bounds
// keep a margin of about 10 over them (orders: +-0.3).
#include "integrate/integrator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace skymbd;

// ---------------------------------------------------------------------------------------------
// Problems with closed-form solutions

class Problem : public Integrable {
 public:
  virtual std::vector<double> initial() const = 0;
  virtual std::vector<double> exact(double t) const = 0;
  StepStatus project(double, double*) override { return StepStatus::ok; }
};

// y'' = -y: (cos t, -sin t)
class Oscillator : public Problem {
 public:
  int stateSize() const override { return 2; }
  StepStatus rhs(double, const double* y, double* f) override {
    f[0] = y[1];
    f[1] = -y[0];
    return StepStatus::ok;
  }
  std::vector<double> initial() const override { return {1.0, 0.0}; }
  std::vector<double> exact(double t) const override { return {std::cos(t), -std::sin(t)}; }
};

// The oscillator with a projection onto its invariant circle |y| = 1 (a manifold the exact
// solution stays on, as the multibody constraints): the projection is not the identity.
class CircleOscillator : public Oscillator {
 public:
  StepStatus project(double, double* y) override {
    const double r = std::hypot(y[0], y[1]);
    y[0] /= r;
    y[1] /= r;
    return StepStatus::ok;
  }
};

// y' = -y^2, y(0) = 1: 1 / (1 + t)
class Riccati : public Problem {
 public:
  int stateSize() const override { return 1; }
  StepStatus rhs(double, const double* y, double* f) override {
    f[0] = -y[0] * y[0];
    return StepStatus::ok;
  }
  std::vector<double> initial() const override { return {1.0}; }
  std::vector<double> exact(double t) const override { return {1.0 / (1.0 + t)}; }
};

// The Kepler problem q'' = -q / |q|^3 from the pericentre of an orbit of eccentricity e (semi-major
// axis 1, period 2 pi): by Kepler's equation E - e sin E = t.
class Kepler : public Problem {
 public:
  explicit Kepler(double e) : e_(e) {}
  int stateSize() const override { return 4; }
  StepStatus rhs(double, const double* y, double* f) override {
    const double r2 = y[0] * y[0] + y[1] * y[1], r3 = r2 * std::sqrt(r2);
    f[0] = y[2];
    f[1] = y[3];
    f[2] = -y[0] / r3;
    f[3] = -y[1] / r3;
    return StepStatus::ok;
  }
  std::vector<double> initial() const override { return {1.0 - e_, 0.0, 0.0, std::sqrt((1.0 + e_) / (1.0 - e_))}; }
  std::vector<double> exact(double t) const override {
    double E = t;
    for (int i = 0; i < 60; ++i) E -= (E - e_ * std::sin(E) - t) / (1.0 - e_ * std::cos(E));
    const double s = std::sqrt(1.0 - e_ * e_), d = 1.0 - e_ * std::cos(E);
    return {std::cos(E) - e_, s * std::sin(E), -std::sin(E) / d, s * std::cos(E) / d};
  }

 private:
  double e_;
};

// A problem whose right-hand side or projection fails as told (the failures counted)
class Faulty : public Oscillator {
 public:
  StepStatus rhs_status = StepStatus::recoverable, project_status = StepStatus::recoverable;
  double rhs_t_bad = 1e300;      // the rhs fails for t beyond this...
  int rhs_failures = 1;          // ...this many times (< 0: always)
  double rhs_y_bound = 1e300;    // and whenever |y_0| or |y_1| exceeds this
  double project_t_bad = 1e300;  // the projection fails for t beyond this...
  int project_failures = 1;      // ...this many times (< 0: always)
  int rhs_failed = 0, project_failed = 0;
  std::vector<double> project_times;  // of every call

  StepStatus rhs(double t, const double* y, double* f) override {
    if (std::abs(y[0]) > rhs_y_bound || std::abs(y[1]) > rhs_y_bound) {
      ++rhs_failed;
      why_ = "the state left its domain";
      return StepStatus::recoverable;
    }
    if (t > rhs_t_bad && (rhs_failures < 0 || rhs_failed < rhs_failures)) {
      ++rhs_failed;
      why_ = "rhs refused at t = " + std::to_string(t);
      return rhs_status;
    }
    return Oscillator::rhs(t, y, f);
  }
  StepStatus project(double t, double*) override {
    project_times.push_back(t);
    if (t > project_t_bad && (project_failures < 0 || project_failed < project_failures)) {
      ++project_failed;
      why_ = "projection refused at t = " + std::to_string(t);
      return project_status;
    }
    return StepStatus::ok;
  }
  std::string lastError() const override { return why_; }

 private:
  std::string why_;
};

struct Outcome {
  bool ok = false;
  std::string error;
  IntegratorStats stats;
  std::vector<double> t;
  std::vector<std::vector<double>> y;
  double max_error = 0.0;  ///< max over the reports and components of |y - exact|
  double end_error = 0.0;  ///< at the last report
};

Outcome solve(Problem& p, const IntegratorOptions& o, const std::vector<double>& times) {
  const std::unique_ptr<Integrator> in = makeIntegrator(p, o);
  std::vector<double> y = p.initial();
  Outcome r;
  r.ok = in->integrate(times, y, [&](double t, const double* ys) {
    r.t.push_back(t);
    r.y.emplace_back(ys, ys + p.stateSize());
    const std::vector<double> ex = p.exact(t);
    double e = 0.0;
    for (int i = 0; i < p.stateSize(); ++i) e = std::max(e, std::abs(ys[i] - ex[static_cast<std::size_t>(i)]));
    r.max_error = std::max(r.max_error, e);
    r.end_error = e;
    return true;
  });
  r.error = in->error();
  r.stats = in->stats();
  return r;
}

std::vector<double> grid(double t_end, double step) {
  std::vector<double> times;
  const long n = std::lround(t_end / step);
  for (long k = 0; k <= n; ++k) times.push_back(static_cast<double>(k) * step);
  times.back() = t_end;
  return times;
}

double observedOrder(double e_h, double e_h2) { return std::log2(e_h / e_h2); }

IntegratorOptions options(const char* method, ErrorNorm norm = ErrorNorm::paper, double tol = 1e-4) {
  IntegratorOptions o;
  o.method = method;
  o.norm = norm;
  o.tol = tol;
  return o;
}

struct Method {
  const char* name;
  int order;
};
void PrintTo(const Method& m, std::ostream* os) { *os << m.name; }

constexpr Method kMethods[] = {{"rkf45", 5}, {"dopri5", 5}, {"tsit5", 5}, {"bs32", 3}, {"rk4", 4}};
constexpr const char* kAdaptive[] = {"rkf45", "dopri5", "tsit5", "bs32"};
constexpr ErrorNorm kNorms[] = {ErrorNorm::paper, ErrorNorm::rms};

// ---------------------------------------------------------------------------------------------
// Order of convergence in fixed steps

class EveryMethod : public ::testing::TestWithParam<Method> {};

TEST_P(EveryMethod, FixedStepsConvergeAtTheMethodsOrder) {
  const Method m = GetParam();
  Oscillator osc;
  Kepler kepler(0.2);
  struct Case {
    const char* what;
    Problem* p;
    double t_end, h;
  };
  // measured observed orders (h -> h/2, h/2 -> h/4):
  //   oscillator to t = 2, h = 0.2:  rkf45 5.04 5.02, dopri5 5.06 5.04, bs32 3.04 3.02, rk4 4.04 4.02
  //   Kepler e = 0.2, one orbit, h = 0.05: rkf45 5.02 4.97, dopri5 5.05 5.07, bs32 2.98 3.00,
  //   rk4 4.21 4.12; the errors at h/4 (>= 2.8e-11) far above rounding (1e-14)
  for (const Case& c : {Case{"oscillator", &osc, 2.0, 0.2}, Case{"Kepler e=0.2", &kepler, 2.0 * std::numbers::pi, 0.05}}) {
    double e[3];
    for (int k = 0; k < 3; ++k) {
      IntegratorOptions o = options(m.name);
      o.fixed_step = c.h / (1 << k);
      const Outcome r = solve(*c.p, o, {0.0, c.t_end});
      ASSERT_TRUE(r.ok) << r.error;
      // every step the same length (the last one shortened to land on the end)
      EXPECT_EQ(r.stats.steps, static_cast<long>(std::ceil(c.t_end / o.fixed_step - 1e-9))) << c.what;
      EXPECT_EQ(r.stats.rejected, 0);
      e[k] = r.end_error;
    }
    const double p1 = observedOrder(e[0], e[1]), p2 = observedOrder(e[1], e[2]);
    std::printf("fixed %s %s: errors %.3g %.3g %.3g, orders %.3f %.3f\n", m.name, c.what, e[0], e[1], e[2], p1, p2);
    EXPECT_NEAR(p1, m.order, 0.3) << c.what << " errors " << e[0] << " " << e[1];
    EXPECT_NEAR(p2, m.order, 0.3) << c.what << " errors " << e[1] << " " << e[2];
    EXPECT_GT(e[2], 1e-13) << c.what << ": rounding, not truncation";
  }
}

// Integrator::step: n steps of h from a state are the fixed-step integration's states at k h
TEST_P(EveryMethod, StepMatchesFixedStepIntegrationAtTheStepEnds) {
  const Method m = GetParam();
  Kepler kepler(0.5);
  const double h = 0.05;
  const int n = 40;
  IntegratorOptions o = options(m.name);
  o.fixed_step = h;
  const Outcome r = solve(kepler, o, grid(n * h, h));
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.t.size(), static_cast<std::size_t>(n + 1));
  const std::unique_ptr<Integrator> in = makeIntegrator(kepler, o);
  std::vector<double> y = kepler.initial();
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(in->step(k * h, y.data(), h), StepStatus::ok) << in->error();
    for (std::size_t i = 0; i < y.size(); ++i)
      worst = std::max(worst, std::abs(y[i] - r.y[static_cast<std::size_t>(k + 1)][i]) / std::max(1.0, std::abs(y[i])));
  }
  std::printf("step %s: against integrate %.3g\n", m.name, worst);
  // measured at most 1e-15 (integrate's k-th step is t_start + k H - t: h to rounding)
  EXPECT_LE(worst, 1e-13);
  EXPECT_EQ(in->stats().steps, n);
  EXPECT_DOUBLE_EQ(in->stats().t_last, n * h);

  // With a projection (the circle): the projection is part of the step, and the steps are those
  // of integrate() with the first stage evaluated at the projected state (reuse_fsal = false).
  // With FSAL reuse (the default) dopri5 and bs32 start each step from f at the unprojected end
  // instead: measured differences at h = 0.1 over 20 steps: dopri5 6.3e-11, bs32 2.3e-6 (rkf45
  // and rk4, without FSAL: 6e-16).
  CircleOscillator circle;
  IntegratorOptions oc = options(m.name);
  oc.fixed_step = 0.1;
  oc.reuse_fsal = false;
  const Outcome rc = solve(circle, oc, grid(2.0, 0.1));
  ASSERT_TRUE(rc.ok) << rc.error;
  const std::unique_ptr<Integrator> pc = makeIntegrator(circle, oc);
  std::vector<double> yc = circle.initial();
  double worst_c = 0.0;
  for (int k = 0; k < 20; ++k) {
    ASSERT_EQ(pc->step(k * 0.1, yc.data(), 0.1), StepStatus::ok);
    EXPECT_NEAR(std::hypot(yc[0], yc[1]), 1.0, 1e-15);
    for (std::size_t i = 0; i < 2; ++i) worst_c = std::max(worst_c, std::abs(yc[i] - rc.y[static_cast<std::size_t>(k + 1)][i]));
  }
  EXPECT_LE(worst_c, 1e-14);
}

TEST_P(EveryMethod, StepFailureLeavesTheStateAndSaysWhy) {
  IntegratorOptions o = options(GetParam().name);
  o.fixed_step = 0.1;
  Faulty f;
  f.rhs_t_bad = 0.5;
  const std::unique_ptr<Integrator> in = makeIntegrator(f, o);
  std::vector<double> y = f.initial();
  ASSERT_EQ(in->step(0.0, y.data(), 0.1), StepStatus::ok);
  const std::vector<double> before = y;
  EXPECT_EQ(in->step(0.45, y.data(), 0.1), StepStatus::recoverable);  // a stage beyond t = 0.5
  EXPECT_EQ(y, before);
  EXPECT_NE(in->error().find("rhs refused"), std::string::npos) << in->error();
  // failed once: the same step now succeeds, and the error is cleared
  EXPECT_EQ(in->step(0.45, y.data(), 0.1), StepStatus::ok);
  EXPECT_TRUE(in->error().empty()) << in->error();

  Faulty g;
  g.project_t_bad = 0.0;
  g.project_status = StepStatus::fatal;
  const std::unique_ptr<Integrator> ig = makeIntegrator(g, o);
  std::vector<double> yg = g.initial();
  EXPECT_EQ(ig->step(0.0, yg.data(), 0.1), StepStatus::fatal);
  EXPECT_EQ(yg, g.initial());
  EXPECT_NE(ig->error().find("projection refused"), std::string::npos) << ig->error();
}

INSTANTIATE_TEST_SUITE_P(integrator, EveryMethod, ::testing::ValuesIn(kMethods),
                         [](const auto& info) { return std::string(info.param.name); });

// ---------------------------------------------------------------------------------------------
// Error control

struct Adaptive {
  const char* method;
  ErrorNorm norm;
};
void PrintTo(const Adaptive& a, std::ostream* os) { *os << a.method << "/" << errorNormName(a.norm); }

std::vector<Adaptive> adaptiveCases() {
  std::vector<Adaptive> v;
  for (const char* m : kAdaptive)
    for (ErrorNorm n : kNorms) v.push_back({m, n});
  return v;
}

class EveryAdaptive : public ::testing::TestWithParam<Adaptive> {};

// The global error at t = 1 against tol 1e-4, 1e-6, 1e-8. Measured error / tol (largest over the
// three tolerances): paper norm at most 0.68 (rkf45, Kepler), rms norm at most 13.5 (rkf45,
// Kepler; the rms norm holds the local error per step, not per unit step, to tol); each 100-fold
// tightening of tol divides the error by 23 or more (dopri5 rms, oscillator; paper: 49 or more),
// asserted: 5 or more. With the error estimate zeroed (checked on a modified copy of
// explicit_rk.cpp) every run takes 2-4 steps whatever tol, and errors reach 2.7e3 - 2.3e7 tol at
// 1e-8: every case fails.
TEST_P(EveryAdaptive, GlobalErrorFollowsTheTolerance) {
  const Adaptive a = GetParam();
  Oscillator osc;
  Riccati riccati;
  Kepler kepler(0.5);
  struct Case {
    const char* what;
    Problem* p;
  };
  for (const Case& c : {Case{"oscillator", &osc}, Case{"Riccati", &riccati}, Case{"Kepler e=0.5", &kepler}}) {
    const double tols[] = {1e-4, 1e-6, 1e-8};
    double err[3];
    long steps[3];
    for (int k = 0; k < 3; ++k) {
      const Outcome r = solve(*c.p, options(a.method, a.norm, tols[k]), {0.0, 1.0});
      ASSERT_TRUE(r.ok) << r.error;
      err[k] = r.end_error;
      steps[k] = r.stats.steps;
      EXPECT_LT(err[k], 100.0 * tols[k]) << c.what << " tol " << tols[k];
      EXPECT_GT(err[k], 0.0) << c.what;
    }
    std::printf("adaptive %s %s %s: error/tol %.3g %.3g %.3g, steps %ld %ld %ld\n", a.method, errorNormName(a.norm),
                c.what, err[0] / tols[0], err[1] / tols[1], err[2] / tols[2], steps[0], steps[1], steps[2]);
    EXPECT_GT(err[0] / err[1], 5.0) << c.what;
    EXPECT_GT(err[1] / err[2], 5.0) << c.what;
    EXPECT_GT(steps[2], 2 * steps[0]) << c.what;
    if (a.norm != ErrorNorm::paper) continue;
    // the paper norm per step (per_unit_step = false) holds the local error to tol rather than
    // tol h: longer steps below h = 1 s (measured: at most 6.1 tol, rkf45 Kepler)
    long steps_per_step = 0, steps_per_unit = 0;
    for (int k = 0; k < 3; ++k) {
      IntegratorOptions o = options(a.method, a.norm, tols[k]);
      o.per_unit_step = false;
      const Outcome r = solve(*c.p, o, {0.0, 1.0});
      ASSERT_TRUE(r.ok) << r.error;
      EXPECT_LT(r.end_error, 100.0 * tols[k]) << c.what << " per step, tol " << tols[k];
      EXPECT_LE(r.stats.steps, steps[k]) << c.what << " per step, tol " << tols[k];
      steps_per_step += r.stats.steps;
      steps_per_unit += steps[k];
    }
    EXPECT_LT(steps_per_step, steps_per_unit) << c.what;
  }
}

// A first step far too large (h_initial = 1.5 s on the oscillator at tol 1e-8) is rejected and
// shrunk until it passes; the answer is as good as from the estimated initial step.
TEST_P(EveryAdaptive, RejectedStepsRecover) {
  const Adaptive a = GetParam();
  Oscillator osc;
  IntegratorOptions o = options(a.method, a.norm, 1e-8);
  o.h_initial = 1.5;
  const Outcome r = solve(osc, o, {0.0, 2.0});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_GT(r.stats.rejected, 0);
  EXPECT_EQ(r.stats.failed, 0);
  const Outcome ref = solve(osc, options(a.method, a.norm, 1e-8), {0.0, 2.0});
  std::printf("rejected %s %s: %ld rejected, error %.3g (estimated h0: %.3g)\n", a.method, errorNormName(a.norm),
              r.stats.rejected, r.end_error, ref.end_error);
  EXPECT_LT(r.end_error, 100.0 * 1e-8);
  EXPECT_LT(r.end_error, 10.0 * ref.end_error + 1e-12);
}

// A recoverable failure of the right-hand side (once, for t > 0.5), of a projection (once, for
// t > 0.5), and of a right-hand side evaluated outside its domain (|y_i| > 1.2, which only a too
// large step reaches): each halves the step, and the run goes on to the right answer.
TEST_P(EveryAdaptive, RecoverableFailuresHalveTheStep) {
  const Adaptive a = GetParam();
  const double tol = 1e-8;
  const std::vector<double> times = grid(3.0, 0.25);
  for (int kind = 0; kind < 3; ++kind) {
    Faulty f;
    IntegratorOptions o = options(a.method, a.norm, tol);
    const char* what = kind == 0 ? "rhs" : kind == 1 ? "projection" : "domain";
    if (kind == 0) f.rhs_t_bad = 0.5;
    if (kind == 1) f.project_t_bad = 0.5;
    if (kind == 2) {
      f.rhs_y_bound = 1.2;
      o.h_initial = 2.0;  // its stages leave |y| <= 1.2
    }
    const Outcome r = solve(f, o, times);
    ASSERT_TRUE(r.ok) << what << ": " << r.error;
    EXPECT_GT(r.stats.failed, 0) << what;
    EXPECT_EQ(r.stats.failed, kind == 1 ? f.project_failed : f.rhs_failed) << what;
    if (kind < 2) {
      EXPECT_EQ(r.stats.failed, 1) << what;
    }
    EXPECT_EQ(r.t.size(), times.size()) << what;
    std::printf("failures %s %s %s: %ld failed, %ld rejected, max error / tol %.3g\n", a.method,
                errorNormName(a.norm), what, r.stats.failed, r.stats.rejected, r.max_error / tol);
    // measured: one failure each, the errors as without it (at most 7.4 tol, bs32 rms)
    EXPECT_LT(r.max_error, 100.0 * tol) << what;
  }
  // the step after the failed projection at t0 + h is exactly half as long: its projection at t0 + h/2
  Faulty f;
  f.project_t_bad = 0.5;
  const Outcome r = solve(f, options(a.method, a.norm, tol), {0.0, 3.0});
  ASSERT_TRUE(r.ok) << r.error;
  const auto& pt = f.project_times;
  std::size_t bad = 0;
  while (bad < pt.size() && !(pt[bad] > 0.5)) ++bad;
  ASSERT_LT(bad + 1, pt.size());
  const double t0 = bad > 0 ? pt[bad - 1] : 0.0;
  EXPECT_NEAR(pt[bad + 1] - t0, 0.5 * (pt[bad] - t0), 1e-14) << "failed at " << pt[bad] << " from " << t0;
}

INSTANTIATE_TEST_SUITE_P(integrator, EveryAdaptive, ::testing::ValuesIn(adaptiveCases()), [](const auto& info) {
  return std::string(info.param.method) + "_" + errorNormName(info.param.norm);
});

// ---------------------------------------------------------------------------------------------
// Failures that stop the run

class EveryAdaptiveMethod : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryAdaptiveMethod, FatalFailureStopsWithTheReasonAndKeepsTheReports) {
  const std::vector<double> times = grid(2.0, 0.1);
  for (int kind = 0; kind < 2; ++kind) {
    Faulty f;
    f.rhs_status = f.project_status = StepStatus::fatal;
    if (kind == 0)
      f.rhs_t_bad = 0.55;
    else
      f.project_t_bad = 0.55;
    const Outcome r = solve(f, options(GetParam(), ErrorNorm::paper, 1e-8), times);
    const char* what = kind == 0 ? "rhs" : "projection";
    EXPECT_FALSE(r.ok) << what;
    EXPECT_NE(r.error.find(kind == 0 ? "rhs refused" : "projection refused"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("integration stopped at t = "), std::string::npos) << r.error;
    EXPECT_EQ(kind == 0 ? f.rhs_failed : f.project_failed, 1) << what << ": fatal is not retried";
    // everything up to the last accepted step reported, correctly, and nothing beyond t = 0.55
    ASSERT_FALSE(r.t.empty());
    EXPECT_LE(r.stats.t_last, 0.55);
    std::size_t expected = 0;
    while (expected < times.size() && times[expected] <= r.stats.t_last + 1e-12) ++expected;
    EXPECT_EQ(r.t.size(), expected) << what << ": t_last " << r.stats.t_last;
    EXPECT_GE(r.t.size(), 5u) << what;  // 0 .. 0.4 at least
    EXPECT_LT(r.max_error, 1e-6) << what;
  }
}

// A recoverable failure that persists: the step halves to h_min, then the run stops naming the
// failure; the reports before it stand.
TEST_P(EveryAdaptiveMethod, PersistentRecoverableFailureStopsAtTheMinimumStep) {
  Faulty f;
  f.rhs_t_bad = 0.55;
  f.rhs_failures = -1;
  const std::vector<double> times = grid(2.0, 0.1);
  const Outcome r = solve(f, options(GetParam(), ErrorNorm::paper, 1e-8), times);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("step size below the minimum"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("rhs refused"), std::string::npos) << r.error;
  std::printf("persistent %s: %ld failed, %ld steps, %ld rejected\n", GetParam(), r.stats.failed, r.stats.steps, r.stats.rejected);
  // halvings from ~0.05 to 1e-14, some undone by the step control between them (measured: rkf45
  // 78, dopri5 43, bs32 36; a step cut by 0.999 instead of halved: 25 000 - 34 000)
  EXPECT_GT(r.stats.failed, 30);
  EXPECT_LT(r.stats.failed, 200);
  EXPECT_NEAR(r.stats.t_last, 0.55, 1e-6);
  EXPECT_EQ(r.t.size(), 6u);  // 0 .. 0.5
  EXPECT_LT(r.max_error, 1e-6);
}

// In fixed steps a failure is not retried with another step: the run stops with the reason.
TEST(integrator, FixedStepFailureStopsTheRun) {
  Faulty f;
  f.rhs_t_bad = 0.55;
  IntegratorOptions o = options("rk4");
  o.fixed_step = 0.01;
  const Outcome r = solve(f, o, grid(1.0, 0.1));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("fixed step"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("rhs refused"), std::string::npos) << r.error;
  EXPECT_EQ(r.t.size(), 6u);  // 0 .. 0.5
  EXPECT_NEAR(r.stats.t_last, 0.55, 1e-12);
  EXPECT_LT(r.max_error, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Report times: the continuous extensions, and the step sequence they leave alone

// One step of h from the exact initial state, reported at theta h inside it: the local error of
// the continuous extension is O(h^(q+1)), q its order (dopri5 4, tsit5 4, bs32 3). Measured local
// orders on the oscillator, h = 0.4 .. 0.05, theta 0.3 and 0.7: dopri5 4.95-5.11, tsit5 (0.2, 0.3)
// 4.91-5.00, bs32 4.00. Without the
// extension (a separate step to theta h) dopri5's is 6.00 (its order 5 plus one).
TEST(integrator, DenseOutputConvergesAtTheInterpolantsOrder) {
  Oscillator osc;
  struct Case {
    const char* method;
    bool dense;
    int local_order;
    double theta[2];
  };
  // (tsit5 at theta 0.7 is one order better on the oscillator, where its interpolant's leading
  // error term nearly vanishes: measured 6.00, 6.00, 5.88)
  for (const Case& c : {Case{"dopri5", true, 5, {0.3, 0.7}}, Case{"tsit5", true, 5, {0.2, 0.3}},
                        Case{"bs32", true, 4, {0.3, 0.7}}, Case{"dopri5", false, 6, {0.3, 0.7}}})
    for (double theta : c.theta) {
      double e[4];
      for (int k = 0; k < 4; ++k) {
        IntegratorOptions o = options(c.method);
        o.fixed_step = 0.4 / (1 << k);
        o.dense_output = c.dense;
        const Outcome r = solve(osc, o, {0.0, theta * o.fixed_step, o.fixed_step});
        ASSERT_TRUE(r.ok) << r.error;
        ASSERT_EQ(r.t.size(), 3u);
        ASSERT_EQ(r.stats.steps, 1);
        const std::vector<double> ex = osc.exact(r.t[1]);
        e[k] = std::max(std::abs(r.y[1][0] - ex[0]), std::abs(r.y[1][1] - ex[1]));
      }
      std::printf("dense %s%s theta %.1f: errors %.3g %.3g %.3g %.3g, local orders %.3f %.3f %.3f\n", c.method,
                  c.dense ? "" : " (no extension)", theta, e[0], e[1], e[2], e[3], observedOrder(e[0], e[1]),
                  observedOrder(e[1], e[2]), observedOrder(e[2], e[3]));
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(observedOrder(e[k], e[k + 1]), c.local_order, 0.3)
            << c.method << " dense " << c.dense << " theta " << theta << " h " << 0.4 / (1 << k);
    }
}

// Reports every 0.01 s and every 0.5 s over two seconds of the Kepler problem (e = 0.5, from the
// pericentre, where the steps are shortest, on towards the apocentre): the same steps, rejections
// and states at the common times, for every adaptive method with and without the continuous
// extension; the fine reports as accurate as the step ends. Measured: identical states
// (difference 0); max report error / tol at most 14.6 (rkf45 rms; dopri5 rms 4.7, bs32 rms 3.7).
TEST_P(EveryAdaptiveMethod, ReportTimesDoNotChangeTheStepSequence) {
  Kepler kepler(0.5);
  const double tol = 1e-7;
  for (ErrorNorm norm : kNorms)
    for (bool dense : {true, false}) {
      IntegratorOptions o = options(GetParam(), norm, tol);
      o.dense_output = dense;
      const Outcome fine = solve(kepler, o, grid(2.0, 0.01));
      const Outcome coarse = solve(kepler, o, grid(2.0, 0.5));
      ASSERT_TRUE(fine.ok && coarse.ok) << fine.error << coarse.error;
      ASSERT_EQ(fine.t.size(), 201u);
      ASSERT_EQ(coarse.t.size(), 5u);
      const std::string what = std::string(errorNormName(norm)) + (dense ? " dense" : " no dense");
      EXPECT_EQ(fine.stats.steps, coarse.stats.steps) << what;
      EXPECT_EQ(fine.stats.rejected, coarse.stats.rejected) << what;
      EXPECT_GT(coarse.stats.steps, 10) << what;  // many report times inside a step
      double diff = 0.0;
      for (std::size_t k = 0; k < coarse.t.size(); ++k) {
        ASSERT_EQ(coarse.t[k], fine.t[50 * k]);
        for (std::size_t i = 0; i < coarse.y[k].size(); ++i)
          diff = std::max(diff, std::abs(coarse.y[k][i] - fine.y[50 * k][i]) / std::max(1.0, std::abs(fine.y[50 * k][i])));
      }
      EXPECT_LE(diff, 1e-12) << what;
      // the continuous extension costs no evaluation; separate steps cost their stages
      const bool extension = dense && std::string(GetParam()) != "rkf45";
      if (extension) {
        EXPECT_EQ(fine.stats.rhs_evals, coarse.stats.rhs_evals) << what;
      } else {
        EXPECT_GT(fine.stats.rhs_evals, coarse.stats.rhs_evals + 100) << what;
      }
      std::printf("reports %s %s: %ld steps %ld rejected, max error / tol %.3g (coarse %.3g)\n", GetParam(),
                  what.c_str(), fine.stats.steps, fine.stats.rejected, fine.max_error / tol, coarse.max_error / tol);
      EXPECT_LT(fine.max_error, 100.0 * tol) << what;
      EXPECT_LT(fine.max_error, 5.0 * coarse.max_error + tol) << what;
    }
}

// The reported states are projected, those from the continuous extension too.
TEST_P(EveryAdaptiveMethod, ReportsAreProjected) {
  CircleOscillator circle;
  for (bool dense : {true, false}) {
    IntegratorOptions o = options(GetParam(), ErrorNorm::rms, 1e-5);
    o.dense_output = dense;
    const Outcome r = solve(circle, o, grid(5.0, 0.01));
    ASSERT_TRUE(r.ok) << r.error;
    for (const auto& y : r.y) ASSERT_NEAR(std::hypot(y[0], y[1]), 1.0, 1e-15) << "dense " << dense;
    EXPECT_LT(r.max_error, 1e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(integrator, EveryAdaptiveMethod, ::testing::ValuesIn(kAdaptive));

// ---------------------------------------------------------------------------------------------
// FSAL reuse

// With the identity projection f at the unprojected end is f at the next step's start: reuse
// changes nothing but saves one evaluation per step after the first. With a true projection
// (the circle) the reused stage is f off the manifold; both converge. Measured (to t = 5, tol
// 1e-8; paper, rms): oscillator dopri5 5.0e-10, 1.5e-8, bs32 4.9e-11, 1.2e-7; circle, reuse and
// fresh: dopri5 1.4e-10 and 1.5e-10, 4.4e-9 and 4.5e-9, bs32 2.0e-14 and 2.3e-14, 5.7e-10 and
// 7.9e-10; evaluations on the circle, reuse and fresh: dopri5 596 and 694, 308 and 358, bs32
// 24206 and 32271, 1814 and 2417.
TEST(integrator, FsalReuseSavesEvaluationsAndBothConverge) {
  for (const char* m : {"dopri5", "tsit5", "bs32"})
    for (ErrorNorm norm : kNorms) {
      Oscillator osc;
      CircleOscillator circle;
      const double tol = 1e-8;
      IntegratorOptions reuse = options(m, norm, tol), fresh = reuse;
      fresh.reuse_fsal = false;
      const std::vector<double> times = grid(5.0, 0.1);
      const Outcome a = solve(osc, reuse, times), b = solve(osc, fresh, times);
      ASSERT_TRUE(a.ok && b.ok);
      EXPECT_EQ(a.stats.steps, b.stats.steps) << m;
      EXPECT_EQ(a.stats.rejected, b.stats.rejected) << m;
      EXPECT_EQ(b.stats.rhs_evals - a.stats.rhs_evals, a.stats.steps - 1) << m;
      for (std::size_t k = 0; k < a.y.size(); ++k) {
        EXPECT_EQ(a.y[k][0], b.y[k][0]) << m << " at " << a.t[k];
        EXPECT_EQ(a.y[k][1], b.y[k][1]) << m << " at " << a.t[k];
      }
      const Outcome c = solve(circle, reuse, times), d = solve(circle, fresh, times);
      ASSERT_TRUE(c.ok && d.ok);
      std::printf("fsal %s %s: errors reuse %.3g fresh %.3g (circle %.3g %.3g), evals %ld %ld\n", m, errorNormName(norm),
                  a.max_error, b.max_error, c.max_error, d.max_error, c.stats.rhs_evals, d.stats.rhs_evals);
      EXPECT_LT(c.stats.rhs_evals, d.stats.rhs_evals) << m;
      for (const Outcome* r : {&a, &c, &d}) EXPECT_LT(r->max_error, 100.0 * tol) << m;
      EXPECT_LT(c.max_error, 10.0 * d.max_error) << m;
    }
}

// ---------------------------------------------------------------------------------------------
// The factory

TEST(integrator, MakeIntegratorNamesAndFixedStepRequirement) {
  Oscillator osc;
  for (double bad : {0.0, -1e-6, 1.0}) {
    IntegratorOptions o;
    o.tol = bad;
    EXPECT_THROW(makeIntegrator(osc, o), std::invalid_argument) << bad;
    o.tol = 1e-4;
    o.rtol = bad == 0.0 ? -1.0 : bad;
    EXPECT_THROW(makeIntegrator(osc, o), std::invalid_argument) << bad;
  }
  EXPECT_EQ(integratorNames(),
            (std::vector<std::string>{"rkf45", "dopri5", "tsit5", "bs32", "rk4", "genalpha", "bdf", "implicit"}));
  IntegratorOptions o;
  EXPECT_EQ(makeIntegrator(osc, o)->name(), "rkf45");  // the default
  for (const Method& m : kMethods) {
    o.method = m.name;
    o.fixed_step = needsFixedStep(m.name) ? 0.1 : 0.0;
    const auto in = makeIntegrator(osc, o);
    EXPECT_EQ(in->name(), m.name);
    EXPECT_EQ(in->order(), m.order);
  }
  o.method = "rk4";
  o.fixed_step = 0.0;
  EXPECT_THROW(makeIntegrator(osc, o), std::invalid_argument);
  try {
    makeIntegrator(osc, o);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fixed step"), std::string::npos) << e.what();
  }
  o.method = "euler";
  o.fixed_step = 0.1;
  EXPECT_THROW(makeIntegrator(osc, o), std::invalid_argument);
  try {
    makeIntegrator(osc, o);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("euler"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("dopri5"), std::string::npos) << e.what();
  }
  EXPECT_EQ(errorNormByName("rms"), ErrorNorm::rms);
  EXPECT_EQ(errorNormByName("paper"), ErrorNorm::paper);
  EXPECT_THROW(errorNormByName("max"), std::invalid_argument);
}

}  // namespace
