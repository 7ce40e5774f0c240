#include "analysis/simulation.hpp"

#include "analysis/redundancy.hpp"
#include "elements/spatial/frame.hpp"

#include <Eigen/SparseCore>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace skymbd {

SimulationOptions SimulationOptions::fromSettings(const Settings& s) {
  SimulationOptions o;
  o.t_end = s.t_end;
  o.report_step = s.report_step;
  o.tol = s.tol;
  o.nr_tol = s.nr_tol;
  o.nr_max_iter = s.nr_max_iter;
  o.max_steps = s.max_steps;
  o.integrator = s.integrator;
  o.error_norm = errorNormByName(s.error_norm);
  o.rtol = s.rtol;
  o.atol = s.atol;
  o.fixed_step = s.fixed_step;
  o.project_every_step = s.projection != "violated";
  return o;
}

Simulation::Simulation(const System& sys, LinearSolver& solver, SimulationOptions options)
    : sys_(sys), an_(sys, solver), opt_(options) {
  // Phi_t for the drivers' power: a second evaluation's buffers only where there are drivers
  // (a million links without any: 160 MB less)
  if (sys.numJoints() > sys.numModelJoints()) ev_t_ = sys.makeEvaluation();
  lambda_.assign(static_cast<std::size_t>(sys.nc()), 0.0);
  // bdf: CVODE's error test sees the projection's corrections (CVodeSetProjFn), so the
  // projection is held to a hundredth of its tolerances (a correction of the size of rtol left
  // to the last moment failed its error test down to h = 1e-14: fourbar at rtol 1e-9, nr_tol 1e-3),
  // but not below 1e-12, where a Newton step's rounding is (an nr_tol below it is the user's)
  proj_tol_ = opt_.nr_tol;
  if (opt_.integrator == "bdf") {
    const IntegratorOptions io = integratorOptions();
    proj_tol_ = std::min(proj_tol_, std::max(kBdfProjectionFloor, 0.01 * std::min(io.rmsRtol(), io.rmsAtol())));
  }
}

void checkRunSettings(const Settings& s) {
  if (std::find(std::begin(kProjectionNames), std::end(kProjectionNames), s.projection) == std::end(kProjectionNames))
    throw std::invalid_argument("projection must be 'always' or 'violated', not '" + s.projection + "'");
  if (needsFixedStep(s.integrator) && !(s.fixed_step > 0.0))
    throw std::invalid_argument("integrator " + s.integrator +
                                " has no error estimate: it needs a fixed step (--fixed-step H, or the model's "
                                "simulation: fixed_step)");
  if (refusesFixedStep(s.integrator) && s.fixed_step > 0.0)
    throw std::invalid_argument("integrator " + s.integrator +
                                " takes no fixed step (it is a multistep method): use rkf45, dopri5, bs32, rk4 or "
                                "genalpha with --fixed-step");
  if (s.fixed_step > s.t_end) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the fixed step %g s is longer than the run (t_end %g s)", s.fixed_step, s.t_end);
    throw std::invalid_argument(buf);
  }
  if (s.t_end / s.report_step > Settings::kMaxReports) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "t_end %g s / report_step %g s makes %.3g report times, more than 1e7: "
                  "raise --report-step or lower --t-end",
                  s.t_end, s.report_step, s.t_end / s.report_step);
    throw std::invalid_argument(buf);
  }
}

std::string nonFiniteState(const Model& m, double t, const double* q, const double* qd, const double* qdd) {
  const auto say = [&](const std::string& column, double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", t);
    return std::string("the state is not finite at t = ") + buf + " s (" + column +
           (std::isnan(x) ? " is not a number" : x > 0 ? " is +infinite" : " is -infinite") +
           "): the model's numbers overflow or the analysis broke down";
  };
  if (m.dimension == 3) {
    // q 7, qd and qdd 6 per body (the angular ones in body axes; named as the columns)
    static const char* names3[] = {"x",  "y",  "z",  "qw", "qx", "qy", "qz", "vx",     "vy",     "vz",
                                   "wx", "wy", "wz", "ax", "ay", "az", "alphax", "alphay", "alphaz"};
    for (std::size_t b = 0; b < m.spatial.bodies.size(); ++b) {
      for (std::size_t k = 0; k < 7; ++k)
        if (!std::isfinite(q[7 * b + k])) return say(m.spatial.bodies[b].name + "." + names3[k], q[7 * b + k]);
      for (std::size_t k = 0; k < 6; ++k) {
        if (!std::isfinite(qd[6 * b + k])) return say(m.spatial.bodies[b].name + "." + names3[7 + k], qd[6 * b + k]);
        if (!std::isfinite(qdd[6 * b + k])) return say(m.spatial.bodies[b].name + "." + names3[13 + k], qdd[6 * b + k]);
      }
    }
    return {};
  }
  static const char* names[] = {"x", "y", "phi", "vx", "vy", "w", "ax", "ay", "alpha"};
  for (std::size_t b = 0; b < m.bodies.size(); ++b)
    for (int k = 0; k < 9; ++k) {
      const double* v = k < 3 ? q : k < 6 ? qd : qdd;
      const double x = v[3 * b + static_cast<std::size_t>(k % 3)];
      if (!std::isfinite(x)) return say(m.bodies[b].name + "." + names[k], x);
    }
  return {};
}

// Spatial models' Newton matrix is the planar one's (ImplicitNewton, 6-column blocks) with the
// loads' Jacobians in the tangent space, K and D, from System::loadJacobiansSpatial (differences:
// the spatial loads have no analytic ones), 144 values a load each; d: the
// tangent b_q of spatialNewtonSolve, r1 its right-hand side.
struct Simulation::SpatialNewton {
  std::vector<double> K, D, d, r1;
};

Simulation::~Simulation() = default;

double Simulation::positionMagnitude(const double* q, int i) const {
  if (sys_.dimension() != 3) return std::abs(q[i]);
  const int b = i / sys_.bodyWidth(), k = i % sys_.bodyWidth();  // k: r (0-2), then the rotation vector
  return k < 3 ? std::abs(q[sys_.bodyPositionWidth() * b + k]) : 1.0;
}

int Simulation::assemble(double t, std::vector<double>& q, std::vector<double>& qd) {
  // relative to the size of the coordinates: far from the origin rounding alone exceeds 1e-10
  // (Analyzer::assemble)
  const NewtonResult r = an_.assemble(t, q.data(), opt_.assembly_tol, opt_.assembly_max_iter);
  if (r.off_scale) {
    const double scale = coordinateScale(q.data(), sys_.nq());
    char buf[160];
    std::snprintf(buf, sizeof buf, "initial conditions: the joints do not close to %.3g (|Phi| = %.3g) at the scale of the coordinates (%.3g)",
                  opt_.assembly_tol * scale, r.residual, scale);
    throw AssemblyError(buf + (r.worst_joint >= 0 ? ", worst joint '" + sys_.jointName(r.worst_joint) + "'" : std::string()));
  }
  if (!r.ok()) throw AssemblyError("initial conditions: " + an_.describeFailure(r));
  const int iterations = r.iterations;
  // rows removed as redundant must hold with the rest: otherwise the over-constraint is not
  // consistent (a loop that cannot close)
  if (!sys_.removedRows().empty()) {
    double pr = 0.0, vr = 0.0;
    int worst = -1;
    an_.residuals(t, q.data(), qd.data(), pr, vr, &worst);
    if (!(pr <= opt_.assembly_tol * coordinateScale(q.data(), sys_.nq()))) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "initial conditions: the joints cannot all close (|Phi| = %.3g at a row removed as redundant",
                    pr);
      throw AssemblyError(buf + (worst >= 0 ? ", " + sys_.elementLabel(worst) : std::string()) +
                          "): the over-constraint is not consistent");
    }
  }
  const linalg::FactorStatus st = an_.velocity(t, q.data(), qd.data());
  if (!st.ok()) throw AssemblyError("initial conditions: velocity analysis failed: " + an_.describeFailure(st));
  return iterations;
}

std::string Simulation::violated(double t, double residual, double scale, int worst, double tol) const {
  char buf[240];
  if (tol > 0.0)
    std::snprintf(buf, sizeof buf,
                  "the constraints are violated at t = %.9g s: |Phi| = %.3g > nr_tol %.3g (coordinates up to %.3g: "
                  "double precision resolves %.3g there)",
                  t, residual, tol, scale, 4 * 2.220446049250313e-16 * scale);
  else
    std::snprintf(buf, sizeof buf, "the constraints are violated at t = %.9g s: |Phi| = %.3g", t, residual);
  std::string s = buf;
  if (worst >= 0) {
    s += ", at " + sys_.elementLabel(worst);
    bool removed = false;
    for (int r = sys_.rowStart(worst); r < sys_.rowStart(worst + 1); ++r) removed = removed || sys_.rowRemoved(r);
    if (removed)
      s += " (removed as redundant at t = 0: it does not hold with the others later)";
  }
  return s;
}

void Simulation::watch(const linalg::FactorStatus& st, double t) {
  if (st.min_row < 0 && st.ok()) return;
  const double ratio = st.ok() ? st.min_ratio : 0.0;
  if (!(ratio < recent_.ratio || ratio < overall_.ratio)) return;  // (most calls: nothing new)
  const int row = an_.constraintRow(st.ok() ? st.min_row : st.pivot);
  const int joint = row >= 0 ? sys_.jointOfRow(row) : -1;
  for (PivotWatch* w : {&recent_, &overall_})
    if (ratio < w->ratio) *w = {ratio, t, joint};
}

std::string Simulation::singularity(const PivotWatch& w) const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s singular configuration at t = %.9g s (pivot ratio %.3g",
                w.ratio < kSingularPivotRatio ? "a" : "near a", w.t, w.ratio);
  std::string s = buf;
  if (w.joint >= 0) s += ", " + sys_.elementLabel(w.joint);
  return s + "): the constraint rows are dependent there (links in line: a locked, dead-centre or change point)";
}

StepStatus Simulation::rhs(double t, const double* y, double* ydot) {
  const int nq = sys_.nq();
  if (opt_.interrupt && *opt_.interrupt) {
    last_error_ = "interrupted";
    return StepStatus::fatal;
  }
  if (opt_.progress && (++progress_count_ & 31u) == 0)
    opt_.progress(t, running_ ? running_->stats().steps : stepStats().steps);
  const int nv = sys_.nv();
  const linalg::FactorStatus st = an_.acceleration(t, y, y + nq, ydot + nq, lambda_.data());
  watch(st, t);
  if (!st.ok()) {
    last_error_ = "acceleration analysis: " + an_.describeFailure(st);
    return StepStatus::recoverable;
  }
  // q' from the velocities (spatial: r' and the quaternions' rates p (x) (0, w') / 2)
  sys_.positionRate(y, y + nq, ydot);
  if (opt_.track_energy) {
    double dissipated = 0.0, input = 0.0;
    sys_.loadPower(t, y, y + nq, dissipated, input);
    ydot[nq + nv] = dissipated;
    ydot[nq + nv + 1] = input + driverPower(t, y, lambda_.data());
  }
  return StepStatus::ok;
}

void Simulation::makeNewton() {
  if (newton_) return;
  if (sys_.dimension() == 3) {
    sp_newton_ = std::make_unique<SpatialNewton>();
    sp_newton_->K.assign(144 * static_cast<std::size_t>(sys_.numLoads()), 0.0);
    sp_newton_->D = sp_newton_->K;
    sp_newton_->d.assign(static_cast<std::size_t>(sys_.nv()), 0.0);
    sp_newton_->r1 = sp_newton_->d;
  }
  newton_ = std::make_unique<ImplicitNewton>(sys_);
  ev_newton_ = sys_.makeEvaluation();
  newton_r1_.assign(static_cast<std::size_t>(sys_.nv()), 0.0);
  newton_r2_.assign(static_cast<std::size_t>(sys_.nc()), 0.0);
}

StepStatus Simulation::setupNewtonMatrix(double t, const double* y, double c_d, double c_k) {
  const int nq = sys_.nq();
  makeNewton();
  linalg::FactorStatus st;
  if (sp_newton_) {
    SpatialNewton& sn = *sp_newton_;
    sys_.evaluate(t, y, y + nq, System::kJacobian, ev_newton_);
    sys_.loadJacobiansSpatial(t, y, y + nq, sn.K.data(), sn.D.data());
    st = newton_->setup(ev_newton_, c_d, c_k, sn.K.data(), sn.D.data());
  } else {
    sys_.evaluate(t, y, y + nq, System::kJacobian | System::kForces | System::kForceJacobians, ev_newton_);
    st = newton_->setup(ev_newton_, c_d, c_k);
  }
  if (!st.ok()) {
    last_error_ = "the Newton matrix of the implicit step is singular: " + st.message();
    return StepStatus::recoverable;
  }
  return StepStatus::ok;
}

StepStatus Simulation::newtonSetup(double t, const double* y, double gamma) {
  newton_gamma_ = gamma;
  // spatial: the orientations where it is set up, for the quaternions' kinematics in newtonSolve
  if (sys_.dimension() == 3) newton_q_.assign(y, y + sys_.nq());
  return setupNewtonMatrix(t, y, gamma, gamma * gamma);
}

StepStatus Simulation::accelerationNewtonSetup(double t, const double* y, double c_q, double c_v) {
  return setupNewtonMatrix(t, y, c_v, c_q);
}

StepStatus Simulation::accelerationNewtonSolve(const double* r, double* x) {
  if (!newton_) {
    last_error_ = "accelerationNewtonSolve() before its setup";
    return StepStatus::fatal;
  }
  // (I - c_v S D - c_q S K) x = r:  [M + E, Phi_q^T; Phi_q, 0] [x; mu] = [M r; Phi_q r]
  sys_.multiplyMass(r, newton_r1_.data());
  sys_.multiplyJacobian(ev_newton_, r, newton_r2_.data());
  newton_->solveKkt(ev_newton_, newton_r1_.data(), newton_r2_.data(), x);
  return StepStatus::ok;
}

StepStatus Simulation::newtonSolve(const double* b, double* x) {
  const int nq = sys_.nq();
  if (!newton_) {
    last_error_ = "newtonSolve() before newtonSetup()";
    return StepStatus::fatal;
  }
  if (sp_newton_) {
    if (newton_q_.size() != static_cast<std::size_t>(nq)) {
      last_error_ = "newtonSolve() after a setup of another method's Newton matrix";
      return StepStatus::fatal;
    }
    spatialNewtonSolve(b, x);
  } else {
    newton_->solve(ev_newton_, newton_gamma_, b, b + nq, x, x + nq);
  }
  for (int i = nq + sys_.nv(); i < stateSize(); ++i) x[i] = b[i];  // the energy integrals: not stiff
  return StepStatus::ok;
}

void Simulation::spatialNewtonSolve(const double* b, double* x) {
  namespace sp = elements::spatial;
  // y = (q, v), q per body (r, p), v per body (r', w in body axes); q' = P(q) v with r' = v and
  // p' = p (x) (0, w) / 2. (I - gamma J) x = b, J as the planar ImplicitNewton takes it (the
  // loads' K and D, not the constraints' nor the gyroscopic terms' derivatives), and the
  // quaternions' rate without its derivative in p (|gamma w| / 2 against 1: a modified Newton):
  //     x_q = b_q + gamma P x_v,
  //     [M + E, Phi_q^T; Phi_q, 0] [x_v; mu] = [M b_v + gamma K d; Phi_q b_v]
  // with d = (b_r, 2 vec(p* (x) b_p)) per body, b_q in the tangent space (the inverse of P:
  // d(P x_v) = x_v), and E = -(gamma D + gamma^2 K) as set up
  SpatialNewton& sn = *sp_newton_;
  const int nq = sys_.nq(), nb = sys_.numBodies();
  const int w = sys_.bodyWidth(), wq = sys_.bodyPositionWidth(), wl = 2 * w;
  const double g = newton_gamma_;
  const double* bq = b;
  const double* bv = b + nq;
  double* d = sn.d.data();  // (nv) the tangent b_q
  for (int k = 0; k < nb; ++k) {
    const double* p = newton_q_.data() + wq * k + 3;
    const double* bp = bq + wq * k + 3;
    const sp::Quat t = sp::quatProduct(sp::quatConjugate(sp::Quat(p[0], p[1], p[2], p[3])),
                                       sp::Quat(bp[0], bp[1], bp[2], bp[3]));
    for (int c = 0; c < 3; ++c) d[w * k + c] = bq[wq * k + c], d[w * k + 3 + c] = 2.0 * t[1 + c];
  }
  double* r1 = sn.r1.data();
  sys_.multiplyMass(bv, r1);
  for (int l = 0; l < sys_.numLoads(); ++l)
    for (int r = 0; r < wl; ++r) {
      const int br = sys_.loadBody(l, r / w);
      if (br == kGround) continue;
      double sum = 0.0;
      for (int c = 0; c < wl; ++c) {
        const int bc = sys_.loadBody(l, c / w);
        if (bc == kGround) continue;
        sum += sn.K[static_cast<std::size_t>(wl * wl) * static_cast<std::size_t>(l) + static_cast<std::size_t>(wl * r + c)] *
               d[w * bc + c % w];
      }
      r1[w * br + r % w] += g * sum;
    }
  sys_.multiplyJacobian(ev_newton_, bv, newton_r2_.data());
  double* xq = x;
  double* xv = x + nq;
  newton_->solveKkt(ev_newton_, r1, newton_r2_.data(), xv);
  for (int k = 0; k < nb; ++k) {
    for (int c = 0; c < 3; ++c) xq[wq * k + c] = bq[wq * k + c] + g * xv[w * k + c];
    double rate[4];
    sp::quaternionRate(newton_q_.data() + wq * k + 3, xv + w * k + 3, rate);
    for (int c = 0; c < 4; ++c) xq[wq * k + 3 + c] = bq[wq * k + 3 + c] + g * rate[c];
  }
}

double Simulation::driverPower(double t, const double* q, const double* lambda) {
  if (sys_.numJoints() == sys_.numModelJoints()) return 0.0;
  sys_.evaluate(t, q, nullptr, System::kPhiT, ev_t_);
  double p = 0.0;
  for (int r = sys_.rowStart(sys_.numModelJoints()); r < sys_.nc(); ++r) p += lambda[r] * ev_t_.Phi_t[r];
  return p;
}

std::vector<double> Simulation::reportTimes() const {
  // k * report_step, the last one exactly t_end
  std::vector<double> times;
  const long n = static_cast<long>(std::floor(opt_.t_end / opt_.report_step + 1e-9));
  for (long k = 0; k <= n; ++k) times.push_back(static_cast<double>(k) * opt_.report_step);
  // t_end itself, unless the last multiple is within rounding of it; and always when it is the
  // only time after 0 (a t_end far below the report step still runs)
  if (opt_.t_end - times.back() > 1e-9 * opt_.report_step || times.size() == 1) times.push_back(opt_.t_end);
  return times;
}

SimulationResult Simulation::runKinematic(const Sink& sink, std::vector<double>& q, std::vector<double>& qd,
                                          SimulationResult res, std::chrono::steady_clock::time_point start) {
  res.kinematic = true;
  const int nq = sys_.nq(), nv = sys_.nv();
  std::vector<double> qdd(static_cast<std::size_t>(nv), 0.0), qs, qds, qdds(qdd), dx(qdd);
  // (q, qd) at t from the solution at t0 (q, qd, qdd there): a Taylor step (in the tangent
  // space: System::retract), then position, velocity and acceleration analyses; the error text,
  // or empty
  auto solveAt = [&](double t0, double t, std::vector<double>& x, std::vector<double>& xd, std::vector<double>& xdd) {
    const double h = t - t0;
    for (int i = 0; i < nv; ++i) dx[i] = h * xd[i] + 0.5 * h * h * xdd[i];
    sys_.retract(x.data(), dx.data());
    const double scale = coordinateScale(x.data(), nq);
    const std::string at = "kinematic analysis at t = " + std::to_string(t) + " s: ";
    recent_ = {};
    const NewtonResult r = an_.position(t, x.data(), opt_.assembly_tol * scale, opt_.assembly_max_iter);
    if (r.iterations > 0 || !r.ok()) watch(r.factor, t);
    // near a singular configuration Newton fails to converge before a pivot is exactly zero
    const std::string near = recent_.ratio < kNearSingularPivotRatio ? singularity(recent_) + ": " : std::string();
    if (!r.ok()) return at + near + an_.describeFailure(r);
    linalg::FactorStatus st = an_.velocity(t, x.data(), xd.data());
    watch(st, t);
    if (!st.ok()) return at + "velocity analysis: " + an_.describeFailure(st);
    st = an_.acceleration(t, x.data(), xd.data(), xdd.data(), lambda_.data());
    watch(st, t);
    if (!st.ok()) return at + "acceleration analysis: " + an_.describeFailure(st);
    return std::string();
  };
  auto powerAt = [&](double t, const std::vector<double>& x, const std::vector<double>& xd, double p[2]) {
    sys_.loadPower(t, x.data(), xd.data(), p[0], p[1]);
    p[1] += driverPower(t, x.data(), lambda_.data());
  };
  double energy[2] = {0.0, 0.0};  // dissipated, input: composite Simpson, 4 panels per report step
  extra_ = opt_.track_energy ? energy : nullptr;
  const std::vector<double> times = reportTimes();
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double t = times[k];
    std::string err;
    if (k > 0) {
      const double t0 = times[k - 1];
      if (opt_.track_energy) {
        // the powers at t0 + h/4, h/2, 3h/4 from solutions of their own, then t: Simpson
        constexpr int kPanels = 4;
        const double h = (t - t0) / kPanels;
        double p[2];
        powerAt(t0, q, qd, p);
        double sum[2] = {p[0], p[1]};
        qs = q, qds = qd, qdds = qdd;
        for (int m = 1; m < kPanels && err.empty(); ++m) {
          err = solveAt(t0 + (m - 1) * h, t0 + m * h, qs, qds, qdds);
          powerAt(t0 + m * h, qs, qds, p);
          for (int c = 0; c < 2; ++c) sum[c] += (m % 2 ? 4.0 : 2.0) * p[c];
        }
        if (err.empty()) err = solveAt(t0, t, q, qd, qdd);
        if (err.empty()) {
          powerAt(t, q, qd, p);
          for (int c = 0; c < 2; ++c) energy[c] += h / 3.0 * (sum[c] + p[c]);
        }
      } else {
        err = solveAt(t0, t, q, qd, qdd);
      }
    } else {
      const linalg::FactorStatus st = an_.acceleration(t, q.data(), qd.data(), qdd.data(), lambda_.data());
      if (!st.ok()) err = "kinematic analysis at t = 0 s: acceleration analysis: " + an_.describeFailure(st);
    }
    if (!err.empty()) {
      res.ok = false;
      res.error = err;
      break;
    }
    double pr = 0.0, vr = 0.0;
    int worst = -1;
    an_.residuals(t, q.data(), qd.data(), pr, vr, &worst);
    res.max_position_residual = std::max(res.max_position_residual, pr);
    res.max_velocity_residual = std::max(res.max_velocity_residual, vr);
    res.max_energy_change = std::max(res.max_energy_change, std::abs(sys_.energy(t, q.data(), qd.data()) - res.energy_initial));
    // every row must hold, those removed as redundant too (two drivers that agree at t = 0 only)
    const double scale = coordinateScale(q.data(), nq);
    if (!(pr <= opt_.assembly_tol * scale * 10.0)) {
      res.ok = false;
      res.error = violated(t, pr, scale, worst);
      break;
    }
    ++res.reports;
    if (!sink(t, q.data(), qd.data(), qdd.data(), lambda_.data())) break;
  }
  extra_ = nullptr;
  res.min_pivot_ratio = overall_.ratio;
  res.min_pivot_t = overall_.t;
  res.min_pivot_joint = overall_.joint;
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

StepStatus Simulation::project(double t, double* y) {
  const int nq = sys_.nq();
  // (projection "violated": no correction where |Phi| <= nr_tol; the velocity analysis then runs
  // at the step's own end, where an FSAL method's last stage left the Jacobian and its
  // factorisation: one solve)
  const NewtonResult r = an_.position(t, y, proj_tol_, opt_.nr_max_iter, !opt_.project_every_step);
  if (r.iterations > 0 || !r.ok()) watch(r.factor, t);
  if (!r.ok()) {
    last_error_ = an_.describeFailure(r);
    return StepStatus::recoverable;
  }
  const linalg::FactorStatus st = an_.velocity(t, y, y + nq);
  watch(st, t);
  if (!st.ok()) {
    last_error_ = "velocity analysis: " + an_.describeFailure(st);
    return StepStatus::recoverable;
  }
  recent_ = {};  // a step accepted and projected: what comes is measured afresh
  return StepStatus::ok;
}

IntegratorOptions Simulation::integratorOptions() const {
  IntegratorOptions io;
  io.method = opt_.integrator;
  io.norm = opt_.error_norm;
  io.tol = opt_.tol;
  io.rtol = opt_.rtol;
  io.atol = opt_.atol;
  io.fixed_step = opt_.fixed_step;
  io.max_steps = opt_.max_steps;
  return io;
}

void Simulation::start() {
  an_.reuseJacobians(true);  // as run()
  std::vector<double> q, qd;
  sys_.initialState(q, qd);
  recent_ = overall_ = {};
  assemble(0.0, q, qd);
  const int nq = sys_.nq();
  y_.assign(static_cast<std::size_t>(stateSize()), 0.0);
  std::copy(q.begin(), q.end(), y_.begin());
  std::copy(qd.begin(), qd.end(), y_.begin() + nq);
  t_ = 0.0;
  IntegratorOptions io = integratorOptions();
  if (refusesFixedStep(io.method))
    throw std::invalid_argument("advance() takes one step at a time: integrator " + io.method +
                                " is a multistep method (use rkf45, dopri5, bs32, rk4 or genalpha)");
  if (!(io.fixed_step > 0.0)) io.fixed_step = 1.0;  // the step is advance()'s; any method may take it
  stepper_ = makeIntegrator(*this, io);
  // laid out here: advance() allocates nothing
  if (isImplicit(io.method)) makeNewton();
}

StepStatus Simulation::advance(double h) {
  if (!stepper_) {
    last_error_ = "advance() before start()";
    return StepStatus::fatal;
  }
  const StepStatus st = stepper_->step(t_, y_.data(), h);
  if (st != StepStatus::ok) {
    last_error_ = stepper_->error();
    return st;
  }
  t_ += h;
  return StepStatus::ok;
}

void Simulation::setState(double t, const double* q, const double* qd, bool project) {
  if (!stepper_) throw std::logic_error("setState() before start()");
  const int nq = sys_.nq(), nv = sys_.nv();
  std::vector<double> qv(q, q + nq), qdv(qd, qd + nv);
  if (project) assemble(t, qv, qdv);
  else sys_.normalizeOrientations(qv.data());
  std::copy(qv.begin(), qv.end(), y_.begin());
  std::copy(qdv.begin(), qdv.end(), y_.begin() + nq);
  std::fill(y_.begin() + nq + nv, y_.end(), 0.0);
  t_ = t;
  IntegratorOptions io = integratorOptions();
  if (!(io.fixed_step > 0.0)) io.fixed_step = 1.0;
  stepper_ = makeIntegrator(*this, io);  // no history of the state it replaces
}

const IntegratorStats& Simulation::stepStats() const {
  static const IntegratorStats none;
  return stepper_ ? stepper_->stats() : none;
}

SimulationResult Simulation::run(const Sink& sink) {
  const auto start = std::chrono::steady_clock::now();
  SimulationResult res;
  // the analyses of a step reuse each other's Jacobian and factorisation where they share a point
  an_.reuseJacobians(true);
  const int nq = sys_.nq();
  std::vector<double> q, qd;
  sys_.initialState(q, qd);
  recent_ = overall_ = {};
  res.assembly_iterations = assemble(0.0, q, qd);
  res.energy_initial = sys_.energy(0.0, q.data(), qd.data());
  if (degreesOfFreedom() == 0 && sys_.nc() > 0) return runKinematic(sink, q, qd, res, start);
  const double scale = coordinateScale(q.data(), nq);  // of the assembled coordinates
  std::vector<double> y(static_cast<std::size_t>(stateSize()), 0.0);
  std::copy(q.begin(), q.end(), y.begin());
  std::copy(qd.begin(), qd.end(), y.begin() + nq);
  const std::vector<double> times = reportTimes();

  const std::unique_ptr<Integrator> integrator = makeIntegrator(*this, integratorOptions());
  Integrator& rk = *integrator;
  running_ = &rk;
  struct Forget {  // running_ dangles once run() returns
    const Integrator*& p;
    ~Forget() { p = nullptr; }
  } forget{running_};
  if (isImplicit(opt_.integrator)) makeNewton();
  res.integrator = rk.name();
  bool sink_failed = false;
  std::vector<double> qdd(static_cast<std::size_t>(sys_.nv()), 0.0);  // at each report
  const bool ok = rk.integrate(times, y, [&](double t, const double* ys) {
    const double* qs = ys;
    const double* vs = ys + nq;
    const linalg::FactorStatus st = an_.acceleration(t, qs, vs, qdd.data(), lambda_.data());
    if (!st.ok()) {
      last_error_ = "acceleration analysis at a report time: " + an_.describeFailure(st);
      sink_failed = true;
      return false;
    }
    double pr = 0.0, vr = 0.0;
    int worst = -1;
    an_.residuals(t, qs, vs, pr, vr, &worst);
    res.max_position_residual = std::max(res.max_position_residual, pr);
    res.max_velocity_residual = std::max(res.max_velocity_residual, vr);
    res.max_energy_change = std::max(res.max_energy_change, std::abs(sys_.energy(t, qs, vs) - res.energy_initial));
    // a state that does not satisfy the constraints to the projection's tolerance is no answer
    if (!(pr <= opt_.nr_tol)) {
      last_error_ = violated(t, pr, scale, worst, opt_.nr_tol);
      sink_failed = true;
      return false;
    }
    ++res.reports;
    extra_ = opt_.track_energy ? ys + nq + sys_.nv() : nullptr;
    const bool go_on = sink(t, qs, vs, qdd.data(), lambda_.data());
    extra_ = nullptr;
    return go_on;
  });
  res.stats = rk.stats();
  if (!ok) {
    res.ok = false;
    res.error = rk.error();
    // the steps that failed met a (nearly) singular matrix: say that, with the residual where
    // the run stands. Measured on C at the last state too (any solver), and as the solver saw it
    int row = -1;
    const double t_y = rk.stats().t_last;
    const double ratio = minPivotRatio(sys_, t_y, y.data(), &row);
    if (ratio < recent_.ratio) recent_ = {ratio, t_y, row >= 0 ? sys_.jointOfRow(row) : -1};
    if (recent_.ratio < kNearSingularPivotRatio) {
      double pr = 0.0, vr = 0.0;
      an_.residuals(t_y, y.data(), y.data() + nq, pr, vr);
      char buf[96];
      std::snprintf(buf, sizeof buf, "; |Phi| = %.3g at the last step", pr);
      // the rows (nearly) dependent there and the joints they depend on
      std::string which;
      for (const RedundantRow& d : findDependentRows(sys_, t_y, y.data(), kNearSingularPivotRatio)) {
        which += which.empty() ? "; " : ", and ";
        which += sys_.elementLabel(d.joint);
        if (d.partners.empty()) continue;
        which += " depends on";
        for (std::size_t p = 0; p < d.partners.size(); ++p)
          which += (p ? ", '" : " '") + sys_.jointName(d.partners[p]) + "'";
      }
      res.error = singularity(recent_) + which + ": " + res.error + buf;
    }
  } else if (sink_failed) {
    res.ok = false;
    res.error = last_error_;
  }
  res.min_pivot_ratio = overall_.ratio;
  res.min_pivot_t = overall_.t;
  res.min_pivot_joint = overall_.joint;
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace skymbd
