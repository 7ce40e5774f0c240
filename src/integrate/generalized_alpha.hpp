// The generalized-alpha method (Chung & Hulbert 1993) for second-order systems with the
// constraints at acceleration level and the projection of q and v after every step: the
// implicit method for stiff models (issue 10), the family of Chrono's and ADAMS' HHT.
//
// With the pseudo-accelerations p of Arnold & Brüls (2007), one step of h from (q, v, a, p):
//     (1 - a_m) p1 + a_m p = (1 - a_f) a1 + a_f a
//     q1 = q + h v + h^2 ((1/2 - beta) p + beta p1),   v1 = v + h ((1 - gamma) p + gamma p1)
//     a1 = a(t + h, q1, v1)      (the Integrable's right-hand side: the acceleration analysis)
// solved for a1 by Newton with N_a = I - c_q da/dq - c_v da/dv, c_q = h^2 beta k, c_v = h gamma k,
// k = (1 - a_f) / (1 - a_m) (Integrable::accelerationNewtonSetup: the stiffness and damping of
// the force elements through the constraint structure), kept over steps while h stays within 20 %
// of the h it was set up for and Newton converges (a modified Newton), set up again otherwise.
// Parameters from the spectral radius at infinity rho (0.7: high frequencies lose 30 % per step):
//     a_m = (2 rho - 1) / (rho + 1),  a_f = rho / (rho + 1),
//     gamma = 1/2 + a_f - a_m,        beta = (gamma + 1/2)^2 / 4      (second order, A-stable).
// Error control: the local error of q estimated as h^2 (beta - gamma/2 + 1/12) (a1 - a) (the
// estimate of Zienkiewicz & Xie 1991, beta - 1/6, with the lag of the pseudo-accelerations) in
// the rms norm (rtol and atol where given, else tol for both); h_new = h clamp(0.9
// err^(-1/3), 0.2, 2), unchanged when the factor is in [1, 1.2) (the Newton matrix stays good).
// Report times: cubic Hermite interpolation of q (from q, v at both ends) and of v (from v, a),
// then the projection. The quadratures (the rest of y) by the trapezoidal rule.
#pragma once

#include "integrate/integrator.hpp"

#include <chrono>

namespace skymbd::integrate {

class GeneralizedAlpha final : public Integrator {
 public:
  GeneralizedAlpha(Integrable& system, IntegratorOptions options, double rho_inf = 0.7);

  bool integrate(const std::vector<double>& times, std::vector<double>& y, const Reporter& report) override;
  StepStatus step(double t, double* y, double h) override;
  std::string name() const override { return "genalpha"; }
  int order() const override { return 2; }

 private:
  using Clock = std::chrono::steady_clock;
  // a_ = f_v(t, y), p_ = a_: the start of a run
  StepStatus initialize(double t, const double* y);
  // One step of h from (t, y, a_, p_): y1_, a1_, p1_ (unprojected), f_ the last right-hand side.
  StepStatus attempt(double t, const double* y, double h);
  double errorNorm(const double* y, double h) const;
  void predict(const double* y, double h, const double* a1, double* y1, double* p1);

  Integrable& sys_;
  IntegratorOptions opt_;
  int n_ = 0, nq_ = 0, nc_ = 0;  // state, velocities (and accelerations), controlled
  int np_ = 0;                    // positions: nq_, or more on a manifold (spatial bodies)
  double rtol_ = 0.0, atol_ = 0.0;
  double am_ = 0.0, af_ = 0.0, beta_ = 0.0, gamma_ = 0.0;
  double h_setup_ = 0.0;  // h of the Newton matrix (0: none)
  std::string reason_;
  std::vector<double> a_, p_, fe_;      // at the current state: accelerations, pseudo, quadratures' f
  std::vector<double> a1_, p1_, y1_, f_, r_, x_, yr_;
  std::vector<double> dq_;  // positions on a manifold: the last predictor's displacement (nq_)
  // step(): the state it returned last, at step_t_
  std::vector<double> step_y_;
  double step_t_ = 0.0;
  bool step_valid_ = false;
};

}  // namespace skymbd::integrate
