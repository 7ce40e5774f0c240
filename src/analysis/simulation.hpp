// Dynamic analysis: consistent initial conditions, then an integrator (RKF45 by default) with
// local-parametrization projection after every accepted step, reporting q, qd, qdd at the report
// times; or, for a real-time loop, one fixed step at a time (start, advance).
#pragma once

#include "analysis/analysis.hpp"
#include "integrate/integrator.hpp"
#include "solvers/newton.hpp"

#include <chrono>
#include <csignal>
#include <functional>
#include <string>
#include <vector>

namespace skymbd {

/// Raised when the initial state cannot be made consistent; what() names residual and joints.
class AssemblyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SimulationOptions {
  double t_end = 5.0;
  double report_step = 0.05;
  double tol = 1e-4;
  /// The position projection's tolerance; bdf: at most 1/100 of its rtol and atol (not below 1e-12).
  double nr_tol = 1e-3;
  int nr_max_iter = 25;
  /// false (Settings::projection "violated"): the position analysis corrects q after a step only
  /// where |Phi| exceeds the projection's tolerance (nr_tol, or bdf's: above) in any row, the
  /// rows removed as redundant included; the velocity analysis runs after every step either way.
  bool project_every_step = true;
  double assembly_tol = 1e-10;  ///< position tolerance of the initial assembly, times max(1, |q|_inf)
  int assembly_max_iter = 200;
  long max_steps = 10000000;
  std::string integrator = "rkf45";  ///< integratorNames()
  ErrorNorm error_norm = ErrorNorm::paper;
  double rtol = 0.0, atol = 0.0;     ///< rms norm (0: tol, then rtol)
  double fixed_step = 0.0;           ///< > 0: fixed steps of this size, no error control
  /// Integrates the energy dissipated by dampers and supplied by actuators, drivers and loads
  /// without a potential alongside the motion (two more state components, outside the error
  /// control: the steps, and so the motion, are the same with and without); read them in the
  /// sink with dissipatedEnergy() and inputEnergy().
  bool track_energy = false;
  /// When set and nonzero (a signal handler's flag), the run stops at the next right-hand side.
  const volatile std::sig_atomic_t* interrupt = nullptr;
  /// When set, called with the time and the steps accepted so far at every 32nd evaluation of
  /// the right-hand side (a progress display; it must be cheap and must not throw).
  std::function<void(double t, long steps)> progress;
  static SimulationOptions fromSettings(const Settings& s);
};

struct SimulationResult {
  bool ok = true;
  std::string error;
  IntegratorStats stats;
  std::string integrator;              ///< the method's name
  int reports = 0;
  double max_position_residual = 0.0;  ///< max |Phi| over the reports
  double max_velocity_residual = 0.0;  ///< max |Phi_q qd + Phi_t| over the reports
  double energy_initial = 0.0;
  double max_energy_change = 0.0;      ///< max |E - E0| over the reports (System::energy)
  double wall_seconds = 0.0;
  int assembly_iterations = 0;
  bool kinematic = false;              ///< no degrees of freedom: solved by kinematic analysis, not integrated
  /// The factorisation closest to singular over the run: its smallest pivot ratio d_i / C_ii
  /// (sin^2 of the angle between a constraint row and the rest; 0 at a singular configuration),
  /// the time and the constraint element of that row (-1 when unknown).
  double min_pivot_ratio = 1.0;
  double min_pivot_t = 0.0;
  int min_pivot_joint = -1;
};

/// Pivot ratios of the mechanisms in examples/ stay above 1e-3 over their runs. A run that
/// fails after a ratio below kNearSingularPivotRatio is reported as near a singular
/// configuration (the CLI warns of a run that passes one below kPassedSingularPivotRatio); below kSingularPivotRatio it is
/// called singular.
inline constexpr double kNearSingularPivotRatio = 1e-5;
/// A run that passes (does not fail) is warned of when its smallest ratio is below this: the
/// ratio is sampled at the stages only, so a passage through a singular configuration shows as
/// a ratio some way above its true minimum (an isosceles slider-crank through its bifurcation:
/// 1.0e-5 or below 1e-5 by the luck of where the stages fall); the examples stay above 1e-3.
inline constexpr double kPassedSingularPivotRatio = 1e-4;
inline constexpr double kSingularPivotRatio = 1e-8;

/// The checks of a combination of settings that Model::validate() does not make: an integrator
/// without an error estimate needs a fixed step, a multistep one takes none, the fixed step
/// fits in the run, at most Settings::kMaxReports report times. Throws std::invalid_argument
/// with the message `skymbd run` prints.
void checkRunSettings(const Settings& s);

/// Why a reported state is not finite, naming its first such value ("the state is not finite at
/// t = 1.5 s (crank.vx is not a number): ..."), as a failed run says it; empty when every value is
/// finite.
std::string nonFiniteState(const Model& m, double t, const double* q, const double* qd, const double* qdd);

class Simulation final : public Integrable {
 public:
  /// (t, q, qd, qdd, lambda) at a report time; return false to stop.
  using Sink = std::function<bool(double t, const double* q, const double* qd, const double* qdd, const double* lambda)>;

  Simulation(const System& sys, LinearSolver& solver, SimulationOptions options);
  ~Simulation() override;

  /// Position then velocity analysis: makes (q, qd) consistent. Throws AssemblyError.
  int assemble(double t, std::vector<double>& q, std::vector<double>& qd);
  /// Assembles the model's initial state and integrates to t_end; a model without degrees of
  /// freedom (every one driven: nc = nq) is solved by kinematic analysis at each report time
  /// instead (position by Newton, then velocity and acceleration; lambda gives the efforts).
  SimulationResult run(const Sink& sink);
  /// Degrees of freedom by Grübler's count: nv - nc, the rows removed as redundant not counted.
  int degreesOfFreedom() const { return sys_.nv() - sys_.nc() + static_cast<int>(sys_.removedRows().size()); }
  /// Within a sink call with track_energy: the energy dissipated and supplied since t = 0.
  double dissipatedEnergy() const { return extra_ ? extra_[0] : 0.0; }
  double inputEnergy() const { return extra_ ? extra_[1] : 0.0; }
  /// Power supplied by the drivers at a state: lambda^T Phi_t over their rows (lambda of the
  /// acceleration analysis there).
  double driverPower(double t, const double* q, const double* lambda);

  // Integrable
  /// y = (q, v, the energy integrals): nq + nv (+ 2) values; spatial models q 7 and v 6 per body.
  int stateSize() const override { return sys_.nq() + sys_.nv() + (opt_.track_energy ? 2 : 0); }
  int controlledSize() const override { return sys_.nq() + sys_.nv(); }
  StepStatus rhs(double t, const double* y, double* ydot) override;
  StepStatus project(double t, double* y) override;
  std::string lastError() const override { return last_error_; }
  /// The implicit methods' Newton matrix through the constraint structure (ImplicitNewton).
  bool hasNewton() const override { return true; }
  StepStatus newtonSetup(double t, const double* y, double gamma) override;
  StepStatus newtonSolve(const double* b, double* x) override;
  /// v (nv values); q (nq: spatial bodies' 7) moved along it by System::retract.
  int secondOrderSize() const override { return sys_.nv(); }
  int positionSize() const override { return sys_.nq(); }
  void retract(double* q, const double* dq) const override { sys_.retract(q, dq); }
  /// |q_i| (planar); spatial: |x|, |y|, |z| of the body's centre, 1 for its rotation angles.
  double positionMagnitude(const double* q, int i) const override;
  StepStatus accelerationNewtonSetup(double t, const double* y, double c_q, double c_v) override;
  StepStatus accelerationNewtonSolve(const double* r, double* x) override;

  Analyzer& analyzer() { return an_; }

  /// Real time, one step at a time: assembles the model's initial state at t = 0 (throws
  /// AssemblyError) and sets up the integrator and everything it needs (std::invalid_argument
  /// for a bad name, or bdf: a multistep method).
  void start();
  /// One step of h from the current state with the options' method, no error control, then the
  /// projection of q and qd; allocates nothing. On a non-ok status the state is unchanged and
  /// lastError() says why. qdd and lambda of the new state: analyzer().acceleration.
  StepStatus advance(double h);
  /// Replaces the state of start()/advance() by (t, q, qd), q nq values, qd nv; project: moved onto
  /// the constraints first (position then velocity analysis; throws AssemblyError when they
  /// cannot be met). The integrator starts afresh from it (no history is kept).
  void setState(double t, const double* q, const double* qd, bool project = true);
  double time() const { return t_; }
  const double* q() const { return y_.data(); }
  const double* qd() const { return y_.data() + sys_.nq(); }
  /// Steps, evaluations and step wall times since start().
  const IntegratorStats& stepStats() const;

 private:
  const System& sys_;
  Analyzer an_;
  SimulationOptions opt_;
  std::string last_error_;
  SimulationResult runKinematic(const Sink& sink, std::vector<double>& q, std::vector<double>& qd, SimulationResult res,
                                std::chrono::steady_clock::time_point start);
  std::vector<double> reportTimes() const;
  // the smallest pivot ratio seen: since the last accepted step, and over the run
  struct PivotWatch {
    double ratio = 1.0, t = 0.0;
    int joint = -1;
  };
  void watch(const linalg::FactorStatus& st, double t);
  /// "the constraints are violated at t = ..." with the joint of the largest residual; tol > 0:
  /// the tolerance it exceeds, with the precision available at that scale.
  std::string violated(double t, double residual, double scale, int worst, double tol = 0.0) const;
  std::string singularity(const PivotWatch& w) const;
  IntegratorOptions integratorOptions() const;
  PivotWatch recent_, overall_;
  std::unique_ptr<Integrator> stepper_;  // start() / advance()
  const Integrator* running_ = nullptr;   // run()'s, while it runs (its steps for the progress)
  unsigned progress_count_ = 0;
  std::unique_ptr<ImplicitNewton> newton_;  // implicit methods, made on their first setup
  struct SpatialNewton;                     // spatial models' load Jacobians and workspace, simulation.cpp
  std::unique_ptr<SpatialNewton> sp_newton_;
  Evaluation ev_newton_;                    // Phi_q, K, D where the Newton matrix was set up
  double newton_gamma_ = 0.0;
  std::vector<double> newton_r1_, newton_r2_;
  std::vector<double> newton_q_;            // spatial bdf: q where the Newton matrix was set up
  double proj_tol_ = 1e-3;                  // the position projection's tolerance (nr_tol; bdf: below its tolerances)
  static constexpr double kBdfProjectionFloor = 1e-12;
  void spatialNewtonSolve(const double* b, double* x);  // newtonSolve of a spatial model
  StepStatus setupNewtonMatrix(double t, const double* y, double c_d, double c_k);
  void makeNewton();  // the implicit methods' Newton solver, laid out once
  std::vector<double> y_;
  double t_ = 0.0;
  std::vector<double> lambda_;      // (nc) the multipliers of rhs() and of the reports
  Evaluation ev_t_;                 // Phi_t for the drivers' power (sized only when there are drivers)
  const double* extra_ = nullptr;   // energy integrals of the state being reported
};

}  // namespace skymbd
