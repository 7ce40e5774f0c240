// Dynamic analysis: consistent initial conditions, then RKF45 with local-parametrization
// projection after every accepted step, reporting q, qd, qdd at the report times.
#pragma once

#include "analysis/analysis.hpp"
#include "integrate/rkf45.hpp"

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
  double nr_tol = 1e-3;
  int nr_max_iter = 25;
  double assembly_tol = 1e-10;  ///< position tolerance of the initial assembly, times max(1, |q|_inf)
  int assembly_max_iter = 200;
  long max_steps = 10000000;
  static SimulationOptions fromSettings(const Settings& s);
};

struct SimulationResult {
  bool ok = true;
  std::string error;
  Rkf45Stats stats;
  int reports = 0;
  double max_position_residual = 0.0;  ///< max |Phi| over the reports
  double max_velocity_residual = 0.0;  ///< max |Phi_q qd + Phi_t| over the reports
  double energy_initial = 0.0;
  double max_energy_change = 0.0;      ///< max |E - E0| over the reports (System::energy)
  double wall_seconds = 0.0;
  int assembly_iterations = 0;
};

class Simulation final : public Integrable {
 public:
  /// (t, q, qd, qdd, lambda) at a report time; return false to stop.
  using Sink = std::function<bool(double t, const double* q, const double* qd, const double* qdd, const double* lambda)>;

  Simulation(const System& sys, LinearSolver& solver, SimulationOptions options);

  /// Position then velocity analysis: makes (q, qd) consistent. Throws AssemblyError.
  int assemble(double t, std::vector<double>& q, std::vector<double>& qd);
  /// Assembles the model's initial state and integrates to t_end.
  SimulationResult run(const Sink& sink);

  // Integrable
  int stateSize() const override { return 2 * sys_.nq(); }
  StepStatus rhs(double t, const double* y, double* ydot) override;
  StepStatus project(double t, double* y) override;
  std::string lastError() const override { return last_error_; }

  Analyzer& analyzer() { return an_; }

 private:
  const System& sys_;
  Analyzer an_;
  SimulationOptions opt_;
  std::string last_error_;
  std::vector<double> qdd_, lambda_;
};

}  // namespace skymbd
