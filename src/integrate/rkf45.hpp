// Runge–Kutta–Fehlberg 4(5) with adaptive steps and projection after every accepted step.
// Knows nothing of multibody systems: it sees only an Integrable.
//
// Choice of propagated solution: the 5th-order one (local extrapolation, as ARKODE's
// ARKODE_FEHLBERG_6_4_5 with q = 5), the error estimate being |y5 - y4|. The error norm is
// the max over components of |y5 - y4| / (tol * max(1, |y|, |y_new|)), divided by min(h, 1)
// for error per unit step (default). Step control: h_new = h * clamp(0.9 * err^(-1/p), 0.2, 5),
// p = 4 per unit step, 5 per step.
//
// Report times: the solution at a report time T inside an accepted step [t, t + h] is computed
// by a separate Fehlberg step of size T - t from the accepted state at t, then projected; that
// step does not touch the step-size control, so report times do not distort it.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace skymbd {

enum class StepStatus { ok, recoverable, fatal };

class Integrable {
 public:
  virtual ~Integrable() = default;
  virtual int stateSize() const = 0;
  /// The leading components under error control and in the initial step estimate (the rest,
  /// such as quadratures of the state, ride along: integrated, never steering the steps).
  virtual int controlledSize() const { return stateSize(); }
  /// ydot = f(t, y).
  virtual StepStatus rhs(double t, const double* y, double* ydot) = 0;
  /// Moves y onto the constraint manifold in place (local parametrization).
  virtual StepStatus project(double t, double* y) = 0;
  /// Text for the last non-ok status.
  virtual std::string lastError() const { return {}; }
};

struct Rkf45Options {
  double tol = 1e-4;         ///< relative and absolute error tolerance
  double h_initial = 0.0;    ///< 0: estimated from the initial derivative
  double h_min = 1e-14;      ///< below this a step failure is fatal
  double h_max = 0.0;        ///< 0: no limit
  long max_steps = 10000000; ///< accepted plus rejected
  /// Error per unit step (the local error divided by min(h, 1 s), as in Burden & Faires'
  /// RKF45): the global error then stays near tol per second simulated. false: per step.
  bool per_unit_step = true;
};

struct Rkf45Stats {
  long steps = 0;            ///< accepted
  long rejected = 0;         ///< by the error test
  long failed = 0;           ///< recoverable failures (rhs or projection), each halving h
  long rhs_evals = 0;
  double h_last = 0.0;
  double t_last = 0.0;       ///< time of the last accepted step (of y after a failure)
};

class Rkf45 {
 public:
  Rkf45(Integrable& system, Rkf45Options options);

  /// Called at each report time with the projected state. Return false to stop.
  using Reporter = std::function<bool(double t, const double* y)>;

  /// Integrates from (times[0], y) through every report time, reporting at each (times[0]
  /// included). Returns true on success; on failure error() says why and everything reported
  /// before the failure has been reported.
  bool integrate(const std::vector<double>& times, std::vector<double>& y, const Reporter& report);

  const Rkf45Stats& stats() const { return stats_; }
  const std::string& error() const { return error_; }

 private:
  // one Fehlberg step of size h from (t, y): y5 into out, error norm returned (< 0 on failure)
  double attempt(double t, const double* y, double h, double* out);

  Integrable& sys_;
  Rkf45Options opt_;
  Rkf45Stats stats_;
  std::string error_;
  StepStatus last_status_ = StepStatus::ok;
  std::string reason_;  // why the last attempt or projection failed
  std::string reason() const { return reason_.empty() ? std::string("repeated failures (no reason given)") : reason_; }
  int n_ = 0;
  int nc_ = 0;  // controlledSize()
  double order_exp_ = 0.2;  // 1/5 per step, 1/4 per unit step
  std::vector<double> k_[6];
  std::vector<double> tmp_, ynew_, yside_, err_;
};

}  // namespace skymbd
