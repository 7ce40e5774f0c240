#include "analysis/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace skymbd {

SimulationOptions SimulationOptions::fromSettings(const Settings& s) {
  SimulationOptions o;
  o.t_end = s.t_end;
  o.report_step = s.report_step;
  o.tol = s.tol;
  o.nr_tol = s.nr_tol;
  o.nr_max_iter = s.nr_max_iter;
  o.max_steps = s.max_steps;
  return o;
}

Simulation::Simulation(const System& sys, LinearSolver& solver, SimulationOptions options)
    : sys_(sys), an_(sys, solver), opt_(options) {
  qdd_.assign(static_cast<std::size_t>(sys.nq()), 0.0);
  lambda_.assign(static_cast<std::size_t>(sys.nc()), 0.0);
}

int Simulation::assemble(double t, std::vector<double>& q, std::vector<double>& qd) {
  // relative to the size of the coordinates: far from the origin rounding alone exceeds 1e-10
  double scale = 1.0;
  for (double v : q) scale = std::max(scale, std::abs(v));
  const NewtonResult r = an_.position(t, q.data(), opt_.assembly_tol * scale, opt_.assembly_max_iter);
  if (!r.ok()) throw AssemblyError("initial conditions: " + an_.describeFailure(r));
  const linalg::FactorStatus st = an_.velocity(t, q.data(), qd.data());
  if (!st.ok()) throw AssemblyError("initial conditions: velocity analysis failed: " + an_.describeFailure(st));
  return r.iterations;
}

StepStatus Simulation::rhs(double t, const double* y, double* ydot) {
  const int nq = sys_.nq();
  const linalg::FactorStatus st = an_.acceleration(t, y, y + nq, ydot + nq, lambda_.data());
  if (!st.ok()) {
    last_error_ = "acceleration analysis: " + an_.describeFailure(st);
    return StepStatus::recoverable;
  }
  std::copy(y + nq, y + 2 * nq, ydot);
  return StepStatus::ok;
}

StepStatus Simulation::project(double t, double* y) {
  const int nq = sys_.nq();
  const NewtonResult r = an_.position(t, y, opt_.nr_tol, opt_.nr_max_iter);
  if (!r.ok()) {
    last_error_ = an_.describeFailure(r);
    return StepStatus::recoverable;
  }
  const linalg::FactorStatus st = an_.velocity(t, y, y + nq);
  if (!st.ok()) {
    last_error_ = "velocity analysis: " + an_.describeFailure(st);
    return StepStatus::recoverable;
  }
  return StepStatus::ok;
}

SimulationResult Simulation::run(const Sink& sink) {
  const auto start = std::chrono::steady_clock::now();
  SimulationResult res;
  const int nq = sys_.nq();
  std::vector<double> q, qd;
  sys_.initialState(q, qd);
  res.assembly_iterations = assemble(0.0, q, qd);
  std::vector<double> y(static_cast<std::size_t>(2 * nq));
  std::copy(q.begin(), q.end(), y.begin());
  std::copy(qd.begin(), qd.end(), y.begin() + nq);
  res.energy_initial = sys_.energy(0.0, q.data(), qd.data());

  // report times k * report_step, the last one exactly t_end
  std::vector<double> times;
  const long n = static_cast<long>(std::floor(opt_.t_end / opt_.report_step + 1e-9));
  for (long k = 0; k <= n; ++k) times.push_back(static_cast<double>(k) * opt_.report_step);
  if (opt_.t_end - times.back() > 1e-9 * opt_.report_step) times.push_back(opt_.t_end);

  Rkf45Options io;
  io.tol = opt_.tol;
  io.max_steps = opt_.max_steps;
  Rkf45 rk(*this, io);
  bool sink_failed = false;
  const bool ok = rk.integrate(times, y, [&](double t, const double* ys) {
    const double* qs = ys;
    const double* vs = ys + nq;
    const linalg::FactorStatus st = an_.acceleration(t, qs, vs, qdd_.data(), lambda_.data());
    if (!st.ok()) {
      last_error_ = "acceleration analysis at a report time: " + an_.describeFailure(st);
      sink_failed = true;
      return false;
    }
    double pr = 0.0, vr = 0.0;
    an_.residuals(t, qs, vs, pr, vr);
    res.max_position_residual = std::max(res.max_position_residual, pr);
    res.max_velocity_residual = std::max(res.max_velocity_residual, vr);
    res.max_energy_change = std::max(res.max_energy_change, std::abs(sys_.energy(t, qs, vs) - res.energy_initial));
    ++res.reports;
    return sink(t, qs, vs, qdd_.data(), lambda_.data());
  });
  res.stats = rk.stats();
  if (!ok) {
    res.ok = false;
    res.error = rk.error();
  } else if (sink_failed) {
    res.ok = false;
    res.error = last_error_;
  }
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace skymbd
