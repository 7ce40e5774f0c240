// Any explicit Runge–Kutta method of butcher.hpp with the step control, error norms and report
// times of integrator.hpp.
#pragma once

#include "integrate/butcher.hpp"
#include "integrate/integrator.hpp"

#include <chrono>

namespace skymbd::integrate {

class ExplicitRungeKutta final : public Integrator {
 public:
  ExplicitRungeKutta(Integrable& system, const ButcherTable& table, IntegratorOptions options);

  bool integrate(const std::vector<double>& times, std::vector<double>& y, const Reporter& report) override;
  StepStatus step(double t, double* y, double h) override;
  std::string name() const override { return tab_.name; }
  int order() const override { return tab_.order; }

 private:
  using Clock = std::chrono::steady_clock;
  // The stages of a step of h from (t, y), the first one taken as it is when have_k1, and the
  // solution into out; false on a failed evaluation (last_status_, reason_).
  bool stages(double t, const double* y, double h, double* out, bool have_k1);
  // The error norm of the step just taken (stages) from y to out (< 0: not finite); uses tmp_.
  double errorNorm(const double* y, const double* out, double h);
  // The continuous extension at t + theta h of the step just taken from y.
  void dense(const double* y, double h, double theta, double* out) const;
  bool eval(double t, const double* y, double* k);
  double initialStep(double t, const double* y);

  Integrable& sys_;
  const ButcherTable& tab_;
  IntegratorOptions opt_;
  StepStatus last_status_ = StepStatus::ok;
  std::string reason_;  // why the last attempt or projection failed
  std::string reason() const { return reason_.empty() ? std::string("repeated failures (no reason given)") : reason_; }
  int n_ = 0;
  int nc_ = 0;          // controlledSize()
  double rtol_ = 0.0, atol_ = 0.0;
  double exp_ = 0.2;    // 1/k of the step control
  bool pi_ = false;
  double alpha_ = 0.0, beta_ = 0.0;  // PI control
  int failed_stage_ = 0;             // the stage whose evaluation failed (stages)
  std::vector<double> k_[kMaxStages];
  std::vector<double> fsal_;  // f at the last step's end (FSAL methods)
  // step(): the state it returned last, at step_t_, whose f is in k_[0] when step_fsal_
  std::vector<double> step_y_;
  double step_t_ = 0.0;
  bool step_fsal_ = false;
  std::vector<double> tmp_, ynew_, yside_;
};

}  // namespace skymbd::integrate
