// The Python module skymbd's compiled part, skymbd._skymbd (pybind11): models read from files or
// text, whole runs (the rows of `skymbd run` as a numpy array), step-by-step simulations for a
// caller's loop, and the analyses at a given state. python/skymbd/__init__.py is the module
// users import: it builds models from dicts and wraps results (docs/api.md).
//
// The run follows `skymbd run` step for step (settings checked by checkRunSettings, redundant
// rows removed as the CLI removes them, the solver by name, the same sink), so its numbers are
// the CLI's to the last bit; the errors are the CLI's messages.
#include <skymbd/skymbd.hpp>

#include "analysis/redundancy.hpp"
#include "solvers/partitioned.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace skymbd;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A failed run or step (the CLI's exit code 3): the message is the CLI's.
class SimulationFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// the settings a call may override (None: the model's)
struct Overrides {
  std::optional<double> t_end, report_step, tol, nr_tol, rtol, atol, fixed_step;
  std::optional<long> max_steps;
  std::optional<std::string> solver, ordering, integrator, error_norm, projection;
  std::optional<int> partition, threads;
  std::string redundant = "remove";
};

void warn(const std::string& message) {
  if (PyErr_WarnEx(PyExc_UserWarning, message.c_str(), 1) < 0) throw py::error_already_set();
}

/// A model with its settings overridden and checked (as the CLI's applyOverrides), its System
/// with the redundant rows removed (as the CLI does), and the solver the settings name.
struct Engine {
  Model model;
  std::unique_ptr<System> sys;
  std::unique_ptr<LinearSolver> solver;

  Engine(const Model& m, const Overrides& o) : model(m) {
    try {
      build(o);
    } catch (const std::invalid_argument& e) {  // said against the model file, as the CLI says it
      const std::string what = e.what(), file = model.mark.file.str();
      if (file.empty() || what.rfind(file, 0) == 0) throw;
      throw std::invalid_argument(file + ": " + what);
    }
  }

 private:
  void build(const Overrides& o) {
    Settings& s = model.settings;
    if (o.solver) s.solver = *o.solver;
    if (o.ordering) s.ordering = *o.ordering;
    if (o.t_end) s.t_end = *o.t_end;
    if (o.report_step) s.report_step = *o.report_step;
    if (o.tol) s.tol = *o.tol;
    if (o.nr_tol) s.nr_tol = *o.nr_tol;
    if (o.max_steps) s.max_steps = *o.max_steps;
    if (o.integrator) s.integrator = *o.integrator;
    if (o.error_norm) s.error_norm = *o.error_norm;
    if (o.rtol) s.rtol = *o.rtol;
    if (o.atol) s.atol = *o.atol;
    if (o.fixed_step) s.fixed_step = *o.fixed_step;
    if (o.projection) s.projection = *o.projection;
    // a value the CLI's options refuse before anything (a negative t_end) said as such, then
    // the CLI's order: the combination of settings, then the model
    if (!(s.t_end > 0.0) || !(s.report_step > 0.0) || !(s.fixed_step >= 0.0) || !(s.tol > 0.0)) model.validate();
    checkRunSettings(s);
    model.validate();
    if (o.partition && (*o.partition < 1 || *o.partition > 100000))
      throw std::invalid_argument("partition must be 1 to 100000 subsystems, not " + std::to_string(*o.partition));
    if (o.threads && (*o.threads < 1 || *o.threads > 1024))
      throw std::invalid_argument("threads must be 1 to 1024, not " + std::to_string(*o.threads));
    if (s.solver != "partitioned" && (o.partition || o.threads))
      throw std::invalid_argument(std::string(o.partition ? "partition" : "threads") +
                                  " applies to the partitioned solver only (add solver='partitioned')");
    if (o.redundant != "remove" && o.redundant != "error")
      throw std::invalid_argument("redundant must be 'remove' or 'error', not '" + o.redundant + "'");
    if ((o.rtol || o.atol) && s.error_norm != "rms" && !isImplicit(s.integrator))
      warn(model.mark.file.str() + (model.mark.file.empty() ? "" : ": ") + "rtol and atol apply to the rms norm (error_norm='rms'); " + s.integrator +
           " with the paper norm uses tol");
    sys = std::make_unique<System>(model);
    const RedundancyReport rep = removeRedundantConstraints(*sys);
    if (!rep.singular.empty()) throw AssemblyError("initial conditions: " + rep.singular);
    if (!rep.removed.empty()) {
      const std::vector<std::string> lines = describeRedundancy(*sys, rep, o.redundant != "error");
      if (o.redundant == "error") {
        std::string all;
        for (const std::string& l : lines) all += (all.empty() ? "" : "; ") + l;
        throw std::invalid_argument("redundant constraints (redundant='error'; the default removes them): " + all);
      }
      for (const std::string& l : lines) warn(model.mark.file.str() + (model.mark.file.empty() ? "" : ": ") + l);
    }
    SolverOptions so;
    so.ordering = s.ordering;
    so.partition = o.partition.value_or(0);
    so.threads = o.threads.value_or(0);
    solver = makeLinearSolver(s.solver, sys->model(), so);
    if (const auto* p = dynamic_cast<const PartitionedSolver*>(solver.get()))
      sys->setThreads(p->threads(), p->partition().body_subsystem);
    solver->analyze(*sys);
  }
};

std::vector<std::string> splitColumns(const std::string& header) {
  std::vector<std::string> out;
  std::stringstream ss(header);
  for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
  return out;
}

/// A 1-D array of n doubles, owning a copy of v.
py::array_t<double> copyOf(const double* v, int n) {
  py::array_t<double> a(n);
  std::copy(v, v + n, a.mutable_data());
  return a;
}

/// A 1-D view of n doubles owned by base (kept alive by the array); read-only unless writable.
py::array_t<double> viewOf(const double* v, int n, py::handle base, bool writable) {
  py::array_t<double> a({static_cast<py::ssize_t>(n)}, {static_cast<py::ssize_t>(sizeof(double))}, v, base);
  if (!writable) py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// What a state vector holds, for the message of one of the wrong length, by the argument's name
/// (q, qd, qdd, lam; another: nothing to add) and the model's dimension.
std::string layoutOf(const std::string& what, int dimension) {
  const bool sp = dimension == 3;
  if (what == "q") return sp ? "x, y, z, qw, qx, qy, qz per body" : "x, y, phi per body";
  if (what == "qd") return sp ? "vx, vy, vz, then the angular velocity in body axes, per body" : "vx, vy, w per body";
  if (what == "qdd") return sp ? "ax, ay, az, then the angular acceleration in body axes, per body" : "ax, ay, alpha per body";
  if (what == "lam") return "one per constraint row";
  return "";
}

/// The doubles of a vector argument of n values. A contiguous, aligned float64 numpy vector of
/// native byte order is read where it lies (no conversion, no reference taken: the call's fast
/// path); anything else (a list, another dtype or layout) is converted into keep first.
/// writable: the argument is filled by the call, so it must be such a vector already.
/// dimension: the model's, for what a wrong length should have held (layoutOf).
double* vectorArg(py::handle h, int n, const char* what, py::object& keep, int dimension, bool writable = false) {
  using py::detail::npy_api;
  const npy_api& api = npy_api::get();
  if (api.PyArray_Check_(h.ptr())) {
    const auto* a = py::detail::array_proxy(h.ptr());
    const auto* d = py::detail::array_descriptor_proxy(a->descr);
    const int need = npy_api::NPY_ARRAY_C_CONTIGUOUS_ | npy_api::NPY_ARRAY_ALIGNED_ | (writable ? npy_api::NPY_ARRAY_WRITEABLE_ : 0);
    if (a->nd == 1 && a->dimensions[0] == n && d->type_num == npy_api::NPY_DOUBLE_ && d->byteorder != '>' &&
        (a->flags & need) == need)
      return reinterpret_cast<double*>(a->data);
  }
  if (writable)
    throw std::invalid_argument(std::string(what) + " must be a writable contiguous float64 vector of " +
                                std::to_string(n) + " values");
  Array conv = Array::ensure(h);
  if (!conv) {
    PyErr_Clear();
    throw std::invalid_argument(std::string(what) + " must be a vector of " + std::to_string(n) + " numbers");
  }
  keep = conv;
  if (conv.ndim() != 1 || conv.shape(0) != n)
    throw std::invalid_argument(std::string(what) + " must be a vector of " + std::to_string(n) + " values" +
                                (layoutOf(what, dimension).empty() ? "" : " (" + layoutOf(what, dimension) + ")") +
                                ", not of shape " +
                                (conv.ndim() == 1 ? std::to_string(conv.shape(0)) : std::to_string(conv.ndim()) + "-d"));
  return conv.mutable_data();
}


/// A vector argument read by vectorArg, kept alive while the call runs.
struct VectorIn {
  py::object keep;
  const double* p;
  VectorIn(py::handle h, int n, const char* what, int dimension) : p(vectorArg(h, n, what, keep, dimension)) {}
};

/// How far from unit a quaternion of q may be where it is used as given (acceleration,
/// reactions, velocity): an integration stage's drift (1e-8 or so over a step) passes, zeros or
/// numbers that are not a quaternion at all do not.
constexpr double kQuaternionSlack = 1e-3;

/// Spatial q: std::invalid_argument when a body's quaternion is not a rotation. made_unit: the
/// call normalizes it first (position, set_state), so any finite nonzero one will do; otherwise
/// it is used as given, as the integrators' stages use theirs (rotationMatrix of p as it is: the
/// numbers are the C++ analyses' own), and must be unit within kQuaternionSlack. NaN passes to
/// the analysis, which says so as it does for a planar q. Planar: nothing.
void checkQuaternions(const System& sys, const double* q, bool made_unit, const char* what) {
  if (sys.dimension() != 3) return;
  for (int b = 0; b < sys.numBodies(); ++b) {
    const double* p = q + 7 * b + 3;
    const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    if (std::isnan(n) || (made_unit ? n > 0.0 && std::isfinite(n) : std::abs(n - 1.0) <= kQuaternionSlack)) continue;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", n);
    throw std::invalid_argument(std::string(what) + ": the quaternion (qw, qx, qy, qz) of body '" +
                                sys.model().bodyName(b) + "' is not a rotation (its norm is " + buf + ")" +
                                (made_unit ? "" : "; it must be unit (position() makes it so)"));
  }
}

/// A number argument (apply's fx, fy, planar torque): TypeError naming it otherwise.
double number(py::handle h, const char* what) {
  try {
    return h.cast<double>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(what) + " must be a number, not a " +
                         std::string(py::str(h.get_type().attr("__name__"))));
  }
}

/// apply(body, ...): body b's applied force and torque set (every one of its values: those not
/// given are zero). Planar fx, fy (or force=(fx, fy)) and a torque; spatial force=(fx, fy, fz)
/// and torque=(tx, ty, tz), global axes (System::appliedForces).
void setApplied(System& sys, int b, py::handle fx, py::handle fy, py::handle force, py::handle torque) {
  const bool spatial = sys.dimension() == 3;
  const int k = sys.bodyWidth();
  double* a = sys.appliedForces() + k * b;
  double in[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const int nf = spatial ? 3 : 2;
  if (!force.is_none()) {
    if (!fx.is_none() || !fy.is_none()) throw std::invalid_argument("apply: give force= or fx=, fy=, not both");
    py::object keep;
    const double* f = vectorArg(force, nf, spatial ? "force (fx, fy, fz)" : "force (fx, fy)", keep, sys.dimension());
    std::copy(f, f + nf, in);
  } else if (spatial && (!fx.is_none() || !fy.is_none())) {
    throw std::invalid_argument("apply: a spatial model takes force=(fx, fy, fz) and torque=(tx, ty, tz), not fx=, fy=");
  } else {
    if (!fx.is_none()) in[0] = number(fx, "fx");
    if (!fy.is_none()) in[1] = number(fy, "fy");
  }
  if (!torque.is_none()) {
    if (spatial) {
      py::object keep;
      const double* t = vectorArg(torque, 3, "torque (tx, ty, tz)", keep, 3);
      std::copy(t, t + 3, in + 3);
    } else {
      in[2] = number(torque, "torque");
    }
  }
  std::copy(in, in + k, a);
}

// ---- a whole run --------------------------------------------------------------------------

// the signal check while a run holds no GIL: at most every 50 ms of wall time
struct SignalWatch {
  volatile std::sig_atomic_t stop = 0;
  std::chrono::steady_clock::time_point next = std::chrono::steady_clock::now();
  bool interrupted = false;
  void poll() {
    const auto now = std::chrono::steady_clock::now();
    if (now < next) return;
    next = now + std::chrono::milliseconds(50);
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      stop = 1;
      interrupted = true;
    }
  }
};

py::tuple simulate(const Model& m, const Overrides& o, bool reactions, bool energy) {
  Engine e(m, o);
  const Model& model = e.model;
  System& sys = *e.sys;
  SimulationOptions so = SimulationOptions::fromSettings(model.settings);
  so.track_energy = energy;
  SignalWatch signals;
  so.interrupt = &signals.stop;
  so.progress = [&signals](double, long) { signals.poll(); };
  Simulation sim(sys, *e.solver, so);
  std::vector<std::string> extra_names;
  if (reactions) extra_names = reactionColumns(model);
  const std::size_t n_reactions = extra_names.size();
  if (energy)
    for (const char* c : {"energy.kinetic", "energy.potential", "energy.dissipated", "energy.input"}) extra_names.push_back(c);
  const std::vector<std::string> columns = splitColumns(output::csvHeader(model, extra_names));
  const std::size_t ncols = columns.size();
  const int nb = sys.numBodies();
  const bool spatial = model.dimension == 3;
  const auto nfields = static_cast<std::size_t>(output::bodyQuantities(model).size());
  std::vector<double> body_values(nfields);  // a spatial body's columns (output::bodyValues: the CSV's numbers)
  std::vector<bool> blank(extra_names.size(), false);  // the reactions a removal leaves undetermined: NaN
  if (reactions && !sys.removedRows().empty()) {
    blank = undeterminedReactions(sys);
    blank.resize(extra_names.size(), false);
  }
  std::vector<double> extra(extra_names.size(), 0.0);
  auto* rows = new std::vector<double>();
  py::capsule owner(rows, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  // room for the rows expected, up to 64 MB at first (a run may stop early; the rest grows)
  const double expected = std::min(model.settings.t_end / model.settings.report_step + 2.0,
                                   64e6 / (8.0 * static_cast<double>(ncols)));
  rows->reserve(static_cast<std::size_t>(expected) * ncols);
  std::string overflow;
  SimulationResult r;
  {
    py::gil_scoped_release nogil;
    r = sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double* lambda) {
      signals.poll();  // a kinematic run evaluates no right-hand side: its reports are polled here
      if (signals.stop) return false;
      overflow = nonFiniteState(model, t, q, qd, qdd);
      if (!overflow.empty()) return false;
      if (reactions) computeReactions(sys, sim.analyzer().evaluation(), q, lambda, extra.data());
      if (energy) {
        double* en = extra.data() + n_reactions;
        en[0] = sys.kineticEnergy(qd);
        en[1] = sys.potentialEnergy(t, q);
        en[2] = sim.dissipatedEnergy();
        en[3] = sim.inputEnergy();
      }
      for (double v : extra)
        if (!std::isfinite(v)) {
          overflow = "a reaction or energy is not finite at t = " + std::to_string(t) + " s";
          return false;
        }
      rows->push_back(t);
      for (int b = 0; b < nb; ++b) {
        if (spatial) {
          output::bodyValues(model, b, q, qd, qdd, body_values.data());
          rows->insert(rows->end(), body_values.begin(), body_values.end());
          continue;
        }
        const int i = 3 * b;
        for (const double* v : {q, qd, qdd}) rows->insert(rows->end(), v + i, v + i + 3);
      }
      for (std::size_t k = 0; k < extra.size(); ++k) rows->push_back(blank[k] ? std::nan("") : extra[k]);
      return true;
    });
  }
  if (signals.interrupted) throw py::error_already_set();  // KeyboardInterrupt, the rows dropped
  if (!overflow.empty()) {
    r.ok = false;
    r.error = overflow;
  }
  const auto nrows = static_cast<py::ssize_t>(rows->size() / ncols);
  py::array_t<double> data({nrows, static_cast<py::ssize_t>(ncols)},
                           {static_cast<py::ssize_t>(ncols * sizeof(double)), static_cast<py::ssize_t>(sizeof(double))},
                           rows->data(), owner);
  py::dict info;
  info["ok"] = r.ok;
  info["error"] = r.error;
  info["integrator"] = r.integrator;
  info["steps"] = r.stats.steps;
  info["rejected"] = r.stats.rejected;
  info["failed"] = r.stats.failed;
  info["evaluations"] = r.stats.rhs_evals;
  info["wall_seconds"] = r.wall_seconds;
  info["max_position_residual"] = r.max_position_residual;
  info["max_velocity_residual"] = r.max_velocity_residual;
  info["energy_initial"] = r.energy_initial;
  info["max_energy_change"] = r.max_energy_change;
  info["kinematic"] = r.kinematic;
  info["min_pivot_ratio"] = r.min_pivot_ratio;
  info["removed_rows"] = static_cast<int>(sys.removedRows().size());
  info["solver"] = e.solver->name();
  return py::make_tuple(columns, data, info);
}

/// The reactions the removal of redundant rows leaves undetermined: NaN, as simulate's (the CLI
/// leaves those cells empty).
void blankUndetermined(const System& sys, py::array_t<double>& out) {
  if (sys.removedRows().empty()) return;
  const std::vector<bool> blank = undeterminedReactions(sys);
  double* v = out.mutable_data();
  for (std::size_t k = 0; k < blank.size() && k < static_cast<std::size_t>(out.size()); ++k)
    if (blank[k]) v[k] = std::nan("");
}

// ---- one analysis at a given state --------------------------------------------------------

class Analysis {
 public:
  Analysis(const Model& m, const Overrides& o)
      : e_(m, o), an_(*e_.sys, *e_.solver), lambda_(static_cast<std::size_t>(e_.sys->nc())) {}
  System& system() { return *e_.sys; }
  Analyzer& analyzer() { return an_; }
  /// Positions (q: 3 per body, spatial 7), velocities (qd, qdd: 3, spatial 6), constraint rows.
  int nq() const { return e_.sys->nq(); }
  int nv() const { return e_.sys->nv(); }
  int nc() const { return e_.sys->nc(); }
  int dim() const { return e_.sys->dimension(); }
  const Model& model() const { return e_.model; }

  /// qdd (and lambda) at (t, q, qd); the arrays qdd and lam filled when given (None: new ones).
  /// The per-call path of a caller's loop: arguments read in place (vectorArg), nothing else.
  py::tuple acceleration(py::handle q, py::handle qd, double t, py::handle qdd, py::handle lam) {
    py::object keep_q, keep_qd, keep;
    const double* qv = vectorArg(q, nq(), "q", keep_q, dim());
    const double* qdv = vectorArg(qd, nv(), "qd", keep_qd, dim());
    checkQuaternions(system(), qv, false, "q");
    py::object out_a = qdd.is_none() ? py::object(py::array_t<double>(nv())) : py::reinterpret_borrow<py::object>(qdd);
    py::object out_l = lam.is_none() ? py::object(py::array_t<double>(nc())) : py::reinterpret_borrow<py::object>(lam);
    double* a = vectorArg(out_a, nv(), "qdd", keep, dim(), true);
    double* l = vectorArg(out_l, nc(), "lam", keep, dim(), true);
    check(an_.acceleration(t, qv, qdv, a, l), t);
    return py::make_tuple(std::move(out_a), std::move(out_l));
  }
  /// Seconds per acceleration analysis at (t, q, qd) over n calls in a C++ loop (qdd and lambda
  /// into buffers): what a call from Python costs less its overhead (bench/python_overhead.py).
  double timeAcceleration(py::handle q, py::handle qd, double t, long n) {
    const VectorIn qin(q, nq(), "q", dim()), qdin(qd, nv(), "qd", dim());
    const double *qv = qin.p, *qdv = qdin.p;
    std::vector<double> a(static_cast<std::size_t>(nv()));
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < n; ++k) an_.acceleration(t, qv, qdv, a.data(), lambda_.data());
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(n);
  }
  py::array_t<double> reactions(py::handle q, py::handle qd, double t) {
    const VectorIn qin(q, nq(), "q", dim()), qdin(qd, nv(), "qd", dim());
    const double *qv = qin.p, *qdv = qdin.p;
    checkQuaternions(system(), qv, false, "q");
    check(an_.acceleration(t, qv, qdv, nullptr, lambda_.data()), t);
    py::array_t<double> out(static_cast<py::ssize_t>(reactionColumns(model()).size()));
    computeReactions(system(), an_.evaluation(), qv, lambda_.data(), out.mutable_data());
    blankUndetermined(system(), out);
    return out;
  }
  /// q moved onto the constraints (position analysis at t; spatial: the quaternions made unit
  /// first, and kept unit by the corrections, System::retract).
  py::array_t<double> position(py::handle q, double t, double tol, int max_iter) {
    const VectorIn qin(q, nq(), "q", dim());
    checkQuaternions(system(), qin.p, true, "q");
    py::array_t<double> out = copyOf(qin.p, nq());
    const NewtonResult r = an_.position(t, out.mutable_data(), tol, max_iter);
    if (!r.ok()) throw SimulationFailure("position analysis at t = " + std::to_string(t) + ": " + an_.describeFailure(r));
    return out;
  }
  py::array_t<double> velocity(py::handle q, py::handle qd, double t) {
    const VectorIn qin(q, nq(), "q", dim()), qdin(qd, nv(), "qd", dim());
    const double* qv = qin.p;
    checkQuaternions(system(), qv, false, "q");
    py::array_t<double> out = copyOf(qdin.p, nv());
    check(an_.velocity(t, qv, out.mutable_data()), t);
    return out;
  }
  /// (max |Phi|, max |Phi_q qd + Phi_t|) at (t, q, qd): how far a state is off the constraints.
  py::tuple residuals(py::handle q, py::handle qd, double t) {
    const VectorIn qin(q, nq(), "q", dim()), qdin(qd, nv(), "qd", dim());
    double pos = 0.0, vel = 0.0;
    an_.residuals(t, qin.p, qdin.p, pos, vel);
    return py::make_tuple(pos, vel);
  }
  void check(const linalg::FactorStatus& st, double t) const {
    if (!st.ok()) throw SimulationFailure("the analysis at t = " + std::to_string(t) + " failed: " + an_.describeFailure(st));
  }
  py::tuple initialState() const {
    std::vector<double> q, qd;
    e_.sys->initialState(q, qd);
    return py::make_tuple(copyOf(q.data(), nq()), copyOf(qd.data(), nv()));
  }

 private:
  Engine e_;
  Analyzer an_;
  std::vector<double> lambda_;  // reactions(), timeAcceleration(): lambda of the analysis
};

// ---- step by step -------------------------------------------------------------------------

class Stepper {
  // the steps are fixed: the settings checked as a run with fixed steps of h (any explicit or
  // one-step implicit method; not bdf)
  static Overrides withStep(const Model& m, Overrides o, double h) {
    if (!(h > 0.0) || !std::isfinite(h))
      throw std::invalid_argument("step must be a positive number of seconds, not " + std::to_string(h));
    if (!o.fixed_step) o.fixed_step = h;
    // no t_end: the caller steps as long as it likes (the check of the step against it is moot)
    if (!o.t_end) o.t_end = std::max(m.settings.t_end, *o.fixed_step);
    return o;
  }

 public:
  Stepper(const Model& m, const Overrides& o, double step)
      : e_(m, withStep(m, o, step)), h_(step) {
    SimulationOptions so = SimulationOptions::fromSettings(e_.model.settings);
    sim_ = std::make_unique<Simulation>(*e_.sys, *e_.solver, so);
    sim_->start();
    qdd_.assign(static_cast<std::size_t>(e_.sys->nv()), 0.0);
    lambda_.assign(static_cast<std::size_t>(e_.sys->nc()), 0.0);
  }
  void step(std::optional<double> h, int n) {
    const double dt = h.value_or(h_);
    if (!(dt > 0.0) || !std::isfinite(dt))
      throw std::invalid_argument("the step must be a positive number of seconds, not " + std::to_string(dt));
    if (n < 1) throw std::invalid_argument("n must be at least 1, not " + std::to_string(n));
    for (int k = 0; k < n; ++k) {
      const StepStatus st = sim_->advance(dt);
      if (st != StepStatus::ok) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.9g", sim_->time());
        throw SimulationFailure(std::string("the step from t = ") + buf + " s failed: " + sim_->lastError());
      }
    }
  }
  void setState(py::handle q, py::handle qd, std::optional<double> t, bool project) {
    const System& sys = *e_.sys;
    if (t && !std::isfinite(*t)) throw std::invalid_argument("t must be a finite time, not " + std::to_string(*t));
    const VectorIn qin(q, sys.nq(), "q", sys.dimension()), qdin(qd, sys.nv(), "qd", sys.dimension());
    checkQuaternions(sys, qin.p, true, "q");  // made unit by setState, projected or not
    try {
      sim_->setState(t.value_or(sim_->time()), qin.p, qdin.p, project);
    } catch (const AssemblyError& e) {  // its message speaks of the initial conditions
      std::string what = e.what();
      const std::string head = "initial conditions: ";
      if (what.rfind(head, 0) == 0) what = what.substr(head.size());
      throw AssemblyError("set_state: " + what);
    }
  }
  py::tuple accelerations() {
    const linalg::FactorStatus st = sim_->analyzer().acceleration(sim_->time(), sim_->q(), sim_->qd(), qdd_.data(), lambda_.data());
    if (!st.ok()) throw SimulationFailure("the acceleration analysis failed: " + sim_->analyzer().describeFailure(st));
    return py::make_tuple(copyOf(qdd_.data(), e_.sys->nv()), copyOf(lambda_.data(), e_.sys->nc()));
  }
  py::array_t<double> reactions() {
    accelerations();
    py::array_t<double> out(static_cast<py::ssize_t>(reactionColumns(e_.model).size()));
    computeReactions(*e_.sys, sim_->analyzer().evaluation(), sim_->q(), lambda_.data(), out.mutable_data());
    blankUndetermined(*e_.sys, out);
    return out;
  }
  Simulation& sim() { return *sim_; }
  System& system() { return *e_.sys; }
  const Model& model() const { return e_.model; }
  double defaultStep() const { return h_; }

 private:
  Engine e_;
  double h_;
  std::unique_ptr<Simulation> sim_;
  std::vector<double> qdd_, lambda_;
};

Overrides overridesFrom(const py::kwargs& kw) {
  Overrides o;
  for (auto item : kw) {
    const std::string key = py::str(item.first);
    const py::handle v = item.second;
    if (v.is_none()) continue;
    try {
    if (key == "t_end") o.t_end = v.cast<double>();
    else if (key == "report_step") o.report_step = v.cast<double>();
    else if (key == "tol") o.tol = v.cast<double>();
    else if (key == "nr_tol") o.nr_tol = v.cast<double>();
    else if (key == "rtol") o.rtol = v.cast<double>();
    else if (key == "atol") o.atol = v.cast<double>();
    else if (key == "fixed_step") o.fixed_step = v.cast<double>();
    else if (key == "max_steps") o.max_steps = v.cast<long>();
    else if (key == "solver") o.solver = v.cast<std::string>();
    else if (key == "ordering") o.ordering = v.cast<std::string>();
    else if (key == "integrator") o.integrator = v.cast<std::string>();
    else if (key == "error_norm") o.error_norm = v.cast<std::string>();
    else if (key == "projection") o.projection = v.cast<std::string>();
    else if (key == "partition") o.partition = v.cast<int>();
    else if (key == "threads") o.threads = v.cast<int>();
    else if (key == "redundant") o.redundant = v.cast<std::string>();
    else throw py::type_error("unexpected keyword argument '" + key + "'");
    } catch (const py::cast_error&) {
      throw py::type_error(key + " cannot be " + std::string(py::str(py::repr(v))) + " (a " +
                           std::string(py::str(v.get_type().attr("__name__"))) + ")");
    }
  }
  return o;
}

std::vector<std::string> names(const Model& m, int what) {
  std::vector<std::string> out;
  if (m.dimension == 3) {
    const SpatialModel& sm = m.spatial;
    if (what == 0) for (const Body3& b : sm.bodies) out.push_back(b.name);
    if (what == 1) for (const Joint3& j : sm.joints) out.push_back(j.name);
    if (what == 2) for (const Driver3& d : sm.drivers) out.push_back(d.name);
    if (what == 3) for (const Load3& l : sm.loads) out.push_back(l.name);
    return out;
  }
  if (what == 0) for (const Body& b : m.bodies) out.push_back(b.name);
  if (what == 1) for (const Joint& j : m.joints) out.push_back(j.name);
  if (what == 2) for (const Driver& d : m.drivers) out.push_back(d.name);
  if (what == 3) for (const Load& l : m.loads) out.push_back(l.name);
  return out;
}

/// Model.body_values: output::bodyValues of every body, one row each (the CSV's numbers).
py::array_t<double> bodyValues(const Model& m, py::handle q, py::handle qd, py::handle qdd) {
  const int nb = m.numBodies(), kq = m.dimension == 3 ? 7 : 3, kv = m.dimension == 3 ? 6 : 3;
  const VectorIn qin(q, kq * nb, "q", m.dimension), qdin(qd, kv * nb, "qd", m.dimension),
      qddin(qdd, kv * nb, "qdd", m.dimension);
  const auto nf = static_cast<py::ssize_t>(output::bodyQuantities(m).size());
  py::array_t<double> out({static_cast<py::ssize_t>(nb), nf});
  for (int b = 0; b < nb; ++b) output::bodyValues(m, b, qin.p, qdin.p, qddin.p, out.mutable_data(b, 0));
  return out;
}

int bodyIndex(const Model& m, const std::string& name) {
  const int b = m.findBody(name);
  if (b < 0) {
    std::string known;
    for (int k = 0; k < m.numBodies(); ++k) known += (known.empty() ? "" : ", ") + m.bodyName(k);
    throw std::invalid_argument("no body '" + name + "' in model " + m.name + " (bodies: " + known + ")");
  }
  return b;
}

}  // namespace

PYBIND11_MODULE(_skymbd, mod) {
  mod.doc() = "skymbd: planar and spatial multibody dynamics by the local parametrization method and a skyline solver";

  static py::exception<ModelError> model_error(mod, "ModelError", PyExc_ValueError);
  static py::exception<AssemblyError> assembly_error(mod, "AssemblyError", PyExc_RuntimeError);
  static py::exception<SimulationFailure> simulation_error(mod, "SimulationError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ModelError& e) {
      py::object err = py::reinterpret_borrow<py::object>(model_error.ptr())(e.what());
      err.attr("file") = e.mark().file.str();
      err.attr("line") = e.mark().line;
      err.attr("column") = e.mark().column;
      err.attr("detail") = e.detail();
      PyErr_SetObject(model_error.ptr(), err.ptr());
    } catch (const AssemblyError& e) {
      assembly_error(e.what());
    } catch (const SimulationFailure& e) {
      simulation_error(e.what());
    }
  });

  py::class_<Model, std::shared_ptr<Model>>(mod, "Model")
      .def_property_readonly("name", [](const Model& m) { return m.name; })
      .def_property_readonly("file", [](const Model& m) { return m.mark.file.str(); })
      .def_property_readonly("bodies", [](const Model& m) { return names(m, 0); })
      .def_property_readonly("joints", [](const Model& m) { return names(m, 1); })
      .def_property_readonly("drivers", [](const Model& m) { return names(m, 2); })
      .def_property_readonly("loads", [](const Model& m) { return names(m, 3); })
      .def_property_readonly("dimension", [](const Model& m) { return m.dimension; },
                             "2 (planar) or 3 (spatial: the model file's dimension: 3)")
      .def_property_readonly("nq", [](const Model& m) { return (m.dimension == 3 ? 7 : 3) * m.numBodies(); },
                             "Position coordinates: 3 per body (x, y, phi), spatial 7 (x, y, z, quaternion w, x, y, z)")
      .def_property_readonly("nv", [](const Model& m) { return 3 * (m.dimension == 3 ? 2 : 1) * m.numBodies(); },
                             "Velocity coordinates: 3 per body, spatial 6 (r', angular velocity)")
      .def_property_readonly("gravity", [](const Model& m) {
             return m.dimension == 3 ? py::make_tuple(m.spatial.gravity.x(), m.spatial.gravity.y(), m.spatial.gravity.z())
                                     : py::make_tuple(m.gravity.x(), m.gravity.y());
           })
      .def_property_readonly("settings",
                             [](const Model& m) {
                               const Settings& s = m.settings;
                               py::dict d;
                               d["t_end"] = s.t_end;
                               d["report_step"] = s.report_step;
                               d["tol"] = s.tol;
                               d["nr_tol"] = s.nr_tol;
                               d["max_steps"] = s.max_steps;
                               d["solver"] = s.solver;
                               d["ordering"] = s.ordering;
                               d["integrator"] = s.integrator;
                               d["error_norm"] = s.error_norm;
                               d["rtol"] = s.rtol;
                               d["atol"] = s.atol;
                               d["fixed_step"] = s.fixed_step;
                               d["projection"] = s.projection;
                               return d;
                             })
      .def("body_index", &bodyIndex, py::arg("name"))
      .def("to_yaml", [](const Model& m) { return io::writeModelYaml(m); })
      .def("columns", [](const Model& m, bool reactions, bool energy) {
             std::vector<std::string> extra;
             if (reactions) extra = reactionColumns(m);
             if (energy)
               for (const char* c : {"energy.kinetic", "energy.potential", "energy.dissipated", "energy.input"}) extra.push_back(c);
             return splitColumns(output::csvHeader(m, extra));
           }, py::arg("reactions") = false, py::arg("energy") = false)
      .def("body_values", &bodyValues, py::arg("q"), py::arg("qd"), py::arg("qdd"),
           "Every body's columns of a result row at the state (q, qd, qdd): a (bodies, 9) array, spatial "
           "(bodies, 19) (angular velocity and acceleration turned into global axes), the CLI's numbers.")
      .def("__repr__", [](const Model& m) {
        return "<skymbd.Model '" + m.name + "'" + (m.dimension == 3 ? " (spatial)" : "") + ": " +
               std::to_string(names(m, 0).size()) + " bodies, " + std::to_string(names(m, 1).size()) + " joints, " +
               std::to_string(names(m, 2).size()) + " drivers, " + std::to_string(names(m, 3).size()) + " loads>";
      });

  mod.def("load", [](const std::string& path) { return std::make_shared<Model>(io::readModelFile(path)); },
          py::arg("path"), "Reads and validates a model file (YAML or JSON); ModelError names file:line:col.");
  mod.def("parse", [](const std::string& text, const std::string& name) {
            return std::make_shared<Model>(io::readModelString(text, name));
          }, py::arg("text"), py::arg("name") = "<string>", "A model from the text of a model file.");
  mod.def("chain", [](int n) { return std::make_shared<Model>(io::makeChain(n)); }, py::arg("n"));
  mod.def("fourbar", []() { return std::make_shared<Model>(io::makeFourbar()); });

  mod.def("_simulate", [](const Model& m, bool reactions, bool energy, const py::kwargs& kw) {
            return simulate(m, overridesFrom(kw), reactions, energy);
          }, py::arg("model"), py::arg("reactions") = false, py::arg("energy") = false);

  py::class_<Analysis>(mod, "Analysis", "The analyses at a state given by the caller (no integration).")
      .def(py::init([](const Model& m, const py::kwargs& kw) { return new Analysis(m, overridesFrom(kw)); }),
           py::arg("model"))
      .def_property_readonly("nq", &Analysis::nq, "Length of q: 3 per body, spatial 7")
      .def_property_readonly("nv", &Analysis::nv, "Length of qd and qdd: 3 per body, spatial 6")
      .def_property_readonly("nc", &Analysis::nc)
      .def_property_readonly("model", [](const Analysis& a) -> const Model& { return a.model(); },
                             py::return_value_policy::reference_internal, "The model, its settings overridden")
      .def("initial_state", &Analysis::initialState,
           "The model's initial (q, qd), as written (not assembled; spatial: the angular velocity turned into body axes).")
      .def("acceleration", &Analysis::acceleration, py::arg("q"), py::arg("qd"), py::arg("t") = 0.0,
           py::arg("qdd") = py::none(), py::arg("lam") = py::none(),
           "(qdd, lambda) at (t, q, qd); pass qdd= and lam= arrays to have them filled instead of new ones. "
           "Spatial: q 7 per body (r, unit quaternion), qd and qdd 6 (r' and the angular velocity, acceleration in "
           "body axes).")
      .def("reactions", &Analysis::reactions, py::arg("q"), py::arg("qd"), py::arg("t") = 0.0,
           "Joint reactions and driver efforts at (t, q, qd), in the order of reaction_columns.")
      .def_property_readonly("reaction_columns", [](const Analysis& a) { return reactionColumns(a.model()); })
      .def("_time_acceleration", &Analysis::timeAcceleration, py::arg("q"), py::arg("qd"), py::arg("t"), py::arg("n"))
      .def("position", &Analysis::position, py::arg("q"), py::arg("t") = 0.0, py::arg("tol") = 1e-10,
           py::arg("max_iter") = 50,
           "q moved onto the constraints by the smallest mass-weighted distance (spatial: quaternions made unit).")
      .def("velocity", &Analysis::velocity, py::arg("q"), py::arg("qd"), py::arg("t") = 0.0,
           "qd projected onto the velocity constraints at q.")
      .def("residuals", &Analysis::residuals, py::arg("q"), py::arg("qd"), py::arg("t") = 0.0,
           "(max |Phi|, max |Phi_q qd + Phi_t|) at (t, q, qd): the position and velocity constraint residuals.")
      .def_property_readonly("applied", [](py::object self) {
             auto& a = self.cast<Analysis&>();
             return viewOf(a.system().appliedForces(), a.nv(), self, true);
           }, "Forces applied from outside at each body's centre of mass, global axes (fx, fy, torque per body; "
              "spatial fx, fy, fz, tx, ty, tz), added to Q; writable.")
      .def("apply", [](Analysis& a, const std::string& body, py::handle fx, py::handle fy, py::handle torque,
                       py::handle force) {
             setApplied(a.system(), bodyIndex(a.model(), body), fx, fy, force, torque);
           }, py::arg("body"), py::arg("fx") = py::none(), py::arg("fy") = py::none(), py::arg("torque") = py::none(),
           py::kw_only(), py::arg("force") = py::none(),
           "Sets a body's applied force and torque, as Simulation.apply.");

  py::class_<Stepper>(mod, "Simulation", "One step at a time, for a caller's loop (controllers).")
      .def(py::init([](const Model& m, double step, const py::kwargs& kw) {
             return new Stepper(m, overridesFrom(kw), step);
           }), py::arg("model"), py::arg("step") = 1e-3)
      .def("step", &Stepper::step, py::arg("h") = py::none(), py::arg("n") = 1,
           "n steps of h (the step given when made, by default), each projected onto the constraints.")
      .def_property_readonly("t", [](Stepper& s) { return s.sim().time(); })
      .def_property_readonly("h", &Stepper::defaultStep)
      .def_property_readonly("model", [](const Stepper& s) -> const Model& { return s.model(); },
                             py::return_value_policy::reference_internal, "The model, its settings overridden")
      .def_property_readonly("q", [](py::object self) {
             auto& s = self.cast<Stepper&>();
             return viewOf(s.sim().q(), s.system().nq(), self, false);
           }, "The coordinates now (a read-only view: copy it to keep it).")
      .def_property_readonly("qd", [](py::object self) {
             auto& s = self.cast<Stepper&>();
             return viewOf(s.sim().qd(), s.system().nv(), self, false);
           }, "The velocities now (a read-only view; spatial: r', then the angular velocity in body axes).")
      .def_property_readonly("nq", [](Stepper& s) { return s.system().nq(); }, "Length of q: 3 per body, spatial 7")
      .def_property_readonly("nv", [](Stepper& s) { return s.system().nv(); }, "Length of qd: 3 per body, spatial 6")
      .def("state", [](Stepper& s) {
             return py::make_tuple(s.sim().time(), copyOf(s.sim().q(), s.system().nq()), copyOf(s.sim().qd(), s.system().nv()));
           }, "(t, q, qd), copies.")
      .def("set_state", &Stepper::setState, py::arg("q"), py::arg("qd"), py::arg("t") = py::none(),
           py::arg("project") = true, "Replaces the state; project: onto the constraints first.")
      .def("accelerations", &Stepper::accelerations,
           "(qdd, lambda) at the state now (spatial qdd: r'' and the angular acceleration in body axes).")
      .def("reactions", &Stepper::reactions, "Joint reactions and driver efforts now (reaction_columns).")
      .def_property_readonly("reaction_columns", [](const Stepper& s) { return reactionColumns(s.model()); })
      .def("energy", [](Stepper& s) {
             return s.system().energy(s.sim().time(), s.sim().q(), s.sim().qd());
           }, "Kinetic plus potential energy now.")
      .def_property_readonly("applied", [](py::object self) {
             auto& s = self.cast<Stepper&>();
             return viewOf(s.system().appliedForces(), s.system().nv(), self, true);
           }, "Forces applied from outside at each body's centre of mass, global axes (fx, fy, torque per body; "
              "spatial fx, fy, fz, tx, ty, tz), added to Q at every evaluation until changed; writable, zero at first.")
      .def("apply", [](Stepper& s, const std::string& body, py::handle fx, py::handle fy, py::handle torque,
                       py::handle force) {
             setApplied(s.system(), bodyIndex(s.model(), body), fx, fy, force, torque);
           }, py::arg("body"), py::arg("fx") = py::none(), py::arg("fy") = py::none(), py::arg("torque") = py::none(),
           py::kw_only(), py::arg("force") = py::none(),
           "Sets the force and torque applied to a body at its centre of mass from now on, global axes (those not "
           "given: zero). Planar: fx, fy (or force=(fx, fy)) and torque; spatial: force=(fx, fy, fz), "
           "torque=(tx, ty, tz).")
      .def_property_readonly("steps", [](Stepper& s) { return s.sim().stepStats().steps; })
      .def_property_readonly("worst_step_seconds", [](Stepper& s) { return s.sim().stepStats().step_seconds_max; });
}
