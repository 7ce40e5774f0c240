// Time integration of y' = f(t, y) with a projection after every step (the local
// parametrization): the contract between the integrators and what they integrate, and the
// integrators by name. Knows nothing of multibody systems: an integrator sees only an Integrable.
//
//   rkf45   Runge–Kutta–Fehlberg 4(5), the paper's method and the default: the 5th-order
//           solution propagated (local extrapolation), |y5 - y4| the error estimate
//   dopri5  Dormand–Prince 5(4) (Hairer, Nørsett & Wanner, Solving ODEs I, II.5): FSAL, a
//           4th-order continuous extension for the report times, PI step control
//   tsit5   Tsitouras 5(4) (2011): FSAL, 7 stages as dopri5 with smaller error coefficients, its
//           own 4th-order continuous extension, PI step control
//   bs32    Bogacki–Shampine 3(2): FSAL, cubic Hermite output; cheap at loose tolerances
//   rk4     the classical 4th-order method, no error estimate: for fixed steps
//   genalpha  the generalized-alpha method (Chung & Hulbert 1993) on the accelerations with the
//           constraints at acceleration level and the projection after every step, as Chrono's
//           and ADAMS' HHT: second order, A-stable, high frequencies damped to rho_inf = 0.7 per
//           step; step control by a local error estimate on q (Zienkiewicz & Xie), its Newton
//           matrix from the Integrable (accelerationNewtonSetup, ...Solve). `implicit` names it:
//           the recommended method for stiff models (generalized_alpha.cpp)
//   bdf     SUNDIALS CVODE's variable-order BDF (orders 1-5, stiff), its Newton matrix from the
//           Integrable (newtonSetup, newtonSolve), the projection after every step through
//           CVodeSetProjFn; rms norm always (the paper norm's tol as rtol and atol) (bdf.cpp)
//
// Each explicit method is a Butcher table (butcher.hpp, data); the step control, the error norm
// and the report times are the same code for all (explicit_rk.cpp).
//
// Error norms, of the local error estimate e over the controlled components:
//   paper  max_i |e_i| / (tol max(1, |y_i|, |y_new,i|)), divided by min(h, 1 s) for the error
//          per unit step (the paper's RKF45 and the default)
//   rms    sqrt(mean_i (e_i / (atol + rtol max(|y_i|, |y_new,i|)))^2), as SUNDIALS and Hairer's
//          codes: a large model is not held to its single worst component
// A step is accepted when the norm is at most 1.
//
// Report times: by the method's continuous extension where it has one (dopri5, bs32; genalpha's
// cubic Hermite, bdf's own polynomial), else by a separate step from the accepted state at t to
// the report time; either way the reported state is projected, and neither touches the step
// sequence, which does not depend on the report times.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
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

  // Implicit methods: the Newton matrix N = I - gamma J of a step, J = df/dy or an
  // approximation of it (a modified Newton converges with any J close enough).
  /// True when newtonSetup and newtonSolve are implemented.
  virtual bool hasNewton() const { return false; }
  /// Sets up and factorises N at (t, y) for this gamma.
  virtual StepStatus newtonSetup(double /*t*/, const double* /*y*/, double /*gamma*/) { return StepStatus::fatal; }
  /// x = N^-1 b with the last setup; allocates nothing.
  virtual StepStatus newtonSolve(const double* /*b*/, double* /*x*/) { return StepStatus::fatal; }

  // Second-order systems, y = (q, v, rest) with v' = a(t, q, v) and q' = v, or, for positions
  // on a manifold (a spatial body's unit quaternion), q moved along v by retract:
  // generalized-alpha iterates on the accelerations.
  /// n of v and of a (0: not a second-order system).
  virtual int secondOrderSize() const { return 0; }
  /// n of q: secondOrderSize() where q' = v, more where q lives on a manifold.
  virtual int positionSize() const { return secondOrderSize(); }
  /// q moved by dq (secondOrderSize() values: a velocity times a time), in place: q + dq where
  /// positionSize() == secondOrderSize() (the default), else along the manifold.
  virtual void retract(double* q, const double* dq) const {
    for (int i = 0; i < secondOrderSize(); ++i) q[i] += dq[i];
  }
  /// The size of the position that velocity coordinate i moves, for error weights: |q_i| where
  /// q' = v (the default); a rotation's angle has none of its own (1).
  virtual double positionMagnitude(const double* q, int i) const { return q[i] < 0.0 ? -q[i] : q[i]; }
  /// Sets up and factorises N_a = I - c_q da/dq - c_v da/dv (or an approximation) at (t, y).
  virtual StepStatus accelerationNewtonSetup(double /*t*/, const double* /*y*/, double /*c_q*/, double /*c_v*/) {
    return StepStatus::fatal;
  }
  /// x = N_a^-1 r (secondOrderSize() values) with the last setup; allocates nothing.
  virtual StepStatus accelerationNewtonSolve(const double* /*r*/, double* /*x*/) { return StepStatus::fatal; }
};

enum class ErrorNorm { paper, rms };
enum class StepControl {
  automatic,  ///< the method's own: I for rkf45 (the paper's), PI for dopri5, tsit5 and bs32
  i,          ///< h_new = h clamp(0.9 err^(-1/k), 0.2, 5)
  pi          ///< Gustafsson's PI as in Hairer's DOPRI5: h_new = h 0.9 err^(-a) err_prev^(b)
};

struct IntegratorOptions {
  std::string method = "rkf45";     ///< integratorNames()
  ErrorNorm norm = ErrorNorm::paper;
  double tol = 1e-4;                ///< paper norm: relative and absolute tolerance
  double rtol = 0.0;                ///< rms norm: relative tolerance (0: tol)
  double atol = 0.0;                ///< rms norm: absolute tolerance (0: rtol)
  /// paper norm: error per unit step (the local error divided by min(h, 1 s), as in Burden &
  /// Faires' RKF45): the global error then stays near tol per second simulated. false: per step.
  bool per_unit_step = true;
  StepControl control = StepControl::automatic;
  /// > 0: every step this long (the last one shortened to land on the end), no error control:
  /// the real-time mode. Any method but bdf; one without an error estimate (rk4) needs it.
  double fixed_step = 0.0;
  double h_initial = 0.0;           ///< 0: estimated from the initial derivative
  double h_min = 1e-14;             ///< below this a step failure is fatal
  double h_max = 0.0;               ///< 0: no limit
  long max_steps = 10000000;        ///< accepted plus rejected
  /// FSAL methods: the last stage of a step, f at its unprojected end, is the next step's first
  /// (one evaluation fewer per step). false: the first stage is evaluated at the projected state.
  bool reuse_fsal = true;
  /// Report times by the continuous extension where the method has one (false: separate steps).
  bool dense_output = true;
  /// The rms norm's tolerances: rtol and atol where given, else tol (and atol = rtol).
  double rmsRtol() const { return rtol > 0.0 ? rtol : tol; }
  double rmsAtol() const { return atol > 0.0 ? atol : rmsRtol(); }
};

struct IntegratorStats {
  long steps = 0;            ///< accepted
  long rejected = 0;         ///< by the error test
  long failed = 0;           ///< recoverable failures (rhs, Newton or projection), each cutting h
  long rhs_evals = 0;
  long newton_setups = 0;    ///< implicit methods: Newton matrices set up and factorised
  double h_last = 0.0;
  double t_last = 0.0;       ///< time of the last accepted step (of y after a failure)
  /// Wall time of the steps: from the end of the previous accepted step to the projection of
  /// this one (its stages, rejected tries and projection; not the reports), largest and sum.
  double step_seconds_max = 0.0;
  double step_seconds_total = 0.0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  /// Called at each report time with the projected state. Return false to stop.
  using Reporter = std::function<bool(double t, const double* y)>;

  /// Integrates from (times[0], y) through every report time, reporting at each (times[0]
  /// included). Returns true on success; on failure error() says why and everything reported
  /// before the failure has been reported. y ends at the last accepted state.
  virtual bool integrate(const std::vector<double>& times, std::vector<double>& y, const Reporter& report) = 0;
  /// One step of exactly h from (t, y), no error control, then the projection: y becomes the
  /// state at t + h. Allocates nothing (a caller's real-time loop). On a non-ok status y is
  /// unchanged and error() says why. FSAL methods reuse the last stage when (t, y) is what the
  /// previous step returned, as integrate() does: steps of h give integrate()'s fixed-step run.
  virtual StepStatus step(double t, double* y, double h) = 0;

  virtual std::string name() const = 0;
  virtual int order() const = 0;
  const IntegratorStats& stats() const { return stats_; }
  const std::string& error() const { return error_; }

 protected:
  // the pieces every integrator's loop shares (integrator.cpp)
  /// error_ = "integration stopped at t = <t>: <why>"; returns false.
  bool stopAt(double t, const std::string& why);
  /// The end of the next step from t: t + h shortened to land on t_end, or with fixed steps
  /// t_start + (accepted + 1) H (free of accumulated rounding); h becomes the step to it.
  double stepEnd(double t, double& h, double t_start, double t_end, double fixed_step) const;
  /// A recoverable failure at t: counted and h multiplied by cut; with fixed steps, or when h
  /// falls below h_min, the run stops (false, error() says why).
  bool recover(double t, double& h, double cut, const IntegratorOptions& opt, const std::string& why);
  /// An accepted step of h that ends at t_end and took `seconds` of wall time.
  void countStep(double h, double t_end, double seconds);
  static std::string number(double v);
  static double endEpsilon(double t_end);  ///< times within this of each other are the same

  IntegratorStats stats_;
  std::string error_;
};

/// The names makeIntegrator takes, the default first.
inline constexpr const char* kIntegratorNames[] = {"rkf45", "dopri5", "tsit5", "bs32", "rk4", "genalpha", "bdf", "implicit"};
/// The implicit methods (they need the Integrable's Newton matrices).
inline bool isImplicit(std::string_view method) { return method == "genalpha" || method == "bdf" || method == "implicit"; }
/// The methods that take no fixed step (bdf: a variable-order multistep method).
inline bool refusesFixedStep(std::string_view method) { return method == "bdf"; }
/// The methods without an error estimate, which run with a fixed step only.
inline bool needsFixedStep(std::string_view method) { return method == "rk4"; }
inline constexpr const char* kErrorNormNames[] = {"paper", "rms"};
std::vector<std::string> integratorNames();
/// The integrator called options.method for system; std::invalid_argument for an unknown name,
/// a method without an error estimate and no fixed step, or tolerances out of range.
std::unique_ptr<Integrator> makeIntegrator(Integrable& system, const IntegratorOptions& options);
/// "paper" or "rms"; std::invalid_argument otherwise.
ErrorNorm errorNormByName(std::string_view name);
const char* errorNormName(ErrorNorm norm);

}  // namespace skymbd
