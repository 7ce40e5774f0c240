#include "integrate/bdf.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skymbd::integrate {

// CVODE's objects and the callbacks into the Integrable. The Newton matrix is the Integrable's:
// a custom SUNMatrix that holds nothing and a custom direct SUNLinearSolver; CVODE's linear
// system function (CVodeSetLinSysFn) is where the Integrable sets up and factorises it, at the
// state and gamma CVODE asks for and when its heuristics ask (every 20 steps, a change of gamma
// by 30 %, a convergence failure), and the solver's solve is Integrable::newtonSolve.
struct CvodeBdf::Impl {
  Integrable& sys;
  IntegratorOptions opt;
  IntegratorStats* stats = nullptr;
  int n = 0, nc = 0;
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr, atol = nullptr, dky = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  std::vector<double> proj;   // the projected state (projection callback, reports)
  std::string reason;         // why the last callback failed
  std::string cvode_error;    // CVODE's own message of its last error

  Impl(Integrable& s, IntegratorOptions o) : sys(s), opt(std::move(o)), n(s.stateSize()), nc(s.controlledSize()) {}
  ~Impl() { release(); }
  void release() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFreeEmpty(LS);
    if (A) SUNMatFreeEmpty(A);
    for (N_Vector* v : {&y, &atol, &dky})
      if (*v) N_VDestroy(*v), *v = nullptr;
    if (ctx) SUNContext_Free(&ctx);
    mem = nullptr, LS = nullptr, A = nullptr, ctx = nullptr;
  }

  static int code(StepStatus s) { return s == StepStatus::ok ? 0 : s == StepStatus::recoverable ? 1 : -1; }
  static Impl& of(void* p) { return *static_cast<Impl*>(p); }

  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* data) {
    Impl& im = of(data);
    ++im.stats->rhs_evals;
    const StepStatus s = im.sys.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    if (s != StepStatus::ok) im.reason = im.sys.lastError();
    return code(s);
  }
  static int project(realtype t, N_Vector ycur, N_Vector corr, realtype, N_Vector, void* data) {
    Impl& im = of(data);
    const double* yc = N_VGetArrayPointer(ycur);
    std::copy(yc, yc + im.n, im.proj.begin());
    const StepStatus s = im.sys.project(t, im.proj.data());
    if (s != StepStatus::ok) {
      im.reason = "projection: " + im.sys.lastError();
      return code(s);
    }
    double* c = N_VGetArrayPointer(corr);
    for (int i = 0; i < im.n; ++i) c[i] = im.proj[i] - yc[i];
    return 0;
  }
  static int linsys(realtype t, N_Vector y, N_Vector, SUNMatrix, booleantype, booleantype* jcur, realtype gamma,
                    void* data, N_Vector, N_Vector, N_Vector) {
    Impl& im = of(data);
    ++im.stats->newton_setups;
    *jcur = SUNTRUE;
    const StepStatus s = im.sys.newtonSetup(t, N_VGetArrayPointer(y), gamma);
    if (s != StepStatus::ok) im.reason = "Newton matrix: " + im.sys.lastError();
    return code(s);
  }
  static int lsSolve(SUNLinearSolver ls, SUNMatrix, N_Vector x, N_Vector b, realtype) {
    Impl& im = of(ls->content);
    const StepStatus s = im.sys.newtonSolve(N_VGetArrayPointer(b), N_VGetArrayPointer(x));
    if (s != StepStatus::ok) im.reason = "Newton solve: " + im.sys.lastError();
    return s == StepStatus::ok ? SUNLS_SUCCESS : s == StepStatus::fatal ? SUNLS_PACKAGE_FAIL_UNREC : SUNLS_PACKAGE_FAIL_REC;
  }
  static void errorHandler(int, const char*, const char* function, char* msg, void* data) {
    of(data).cvode_error = std::string(function) + ": " + msg;
  }

  void check(int flag, const char* what) {
    if (flag < 0) throw std::runtime_error(std::string("CVODE: ") + what + " failed (" + CVodeGetReturnFlagName(flag) + ")");
  }
  void create(double t0, const double* y0) {
    release();  // a second integrate() starts afresh
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("CVODE: cannot create a context");
    y = N_VNew_Serial(n, ctx);
    atol = N_VNew_Serial(n, ctx);
    dky = N_VNew_Serial(n, ctx);
    if (!y || !atol || !dky) throw std::bad_alloc();
    std::copy(y0, y0 + n, N_VGetArrayPointer(y));
    // the rms norm always: rtol and atol where given, else tol
    const double rtol = opt.rmsRtol(), abs = opt.rmsAtol();
    double* a = N_VGetArrayPointer(atol);
    // quadratures outside the error control: a weight next to 0
    for (int i = 0; i < n; ++i) a[i] = i < nc ? abs : 1e300;
    mem = CVodeCreate(CV_BDF, ctx);
    if (!mem) throw std::runtime_error("CVODE: cannot create the integrator");
    check(CVodeSetErrHandlerFn(mem, errorHandler, this), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem, rhs, t0, y), "CVodeInit");
    check(CVodeSVtolerances(mem, rtol, atol), "CVodeSVtolerances");
    check(CVodeSetUserData(mem, this), "CVodeSetUserData");
    // CVODE counts its step limit per call, which is one step here (CV_ONE_STEP): the loop
    // below holds max_steps
    check(CVodeSetMaxNumSteps(mem, -1), "CVodeSetMaxNumSteps");
    if (opt.h_initial > 0.0) check(CVodeSetInitStep(mem, opt.h_initial), "CVodeSetInitStep");
    if (opt.h_max > 0.0) check(CVodeSetMaxStep(mem, opt.h_max), "CVodeSetMaxStep");
    check(CVodeSetMinStep(mem, opt.h_min), "CVodeSetMinStep");
    // the Newton matrix: the Integrable's, through an empty matrix and a custom direct solver
    A = SUNMatNewEmpty(ctx);
    LS = SUNLinSolNewEmpty(ctx);
    if (!A || !LS) throw std::bad_alloc();
    A->ops->getid = [](SUNMatrix) { return SUNMATRIX_CUSTOM; };
    LS->content = this;
    LS->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
    LS->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
    LS->ops->setup = [](SUNLinearSolver, SUNMatrix) { return 0; };
    LS->ops->solve = lsSolve;
    check(CVodeSetLinearSolver(mem, LS, A), "CVodeSetLinearSolver");
    check(CVodeSetLinSysFn(mem, linsys), "CVodeSetLinSysFn");
    // the local parametrization: q and qd projected after every step
    check(CVodeSetProjFn(mem, project), "CVodeSetProjFn");
    check(CVodeSetProjErrEst(mem, SUNFALSE), "CVodeSetProjErrEst");
    proj.assign(static_cast<std::size_t>(n), 0.0);
  }
  std::string failure(int flag) const {
    std::string s = CVodeGetReturnFlagName(flag);
    if (!reason.empty()) s += ": " + reason;
    else if (!cvode_error.empty()) s += ": " + cvode_error;
    return s;
  }
};

CvodeBdf::CvodeBdf(Integrable& system, IntegratorOptions options)
    : impl_(std::make_unique<Impl>(system, std::move(options))) {
  if (!system.hasNewton()) throw std::invalid_argument("integrator bdf needs a Newton matrix, which this system does not have");
  if (impl_->opt.fixed_step > 0.0) throw std::invalid_argument("integrator bdf takes no fixed step: use an explicit method");
}

CvodeBdf::~CvodeBdf() = default;

StepStatus CvodeBdf::step(double, double*, double) {
  error_ = "bdf is a multistep method: fixed steps are the explicit methods' (rkf45, dopri5, bs32, rk4)";
  return StepStatus::fatal;
}

bool CvodeBdf::integrate(const std::vector<double>& times, std::vector<double>& yv, const Reporter& report) {
  using Clock = std::chrono::steady_clock;
  error_.clear();
  stats_ = {};
  Impl& im = *impl_;
  im.stats = &stats_;
  if (times.empty()) return true;
  double t = times.front();
  stats_.t_last = t;
  if (!report(t, yv.data())) return true;
  if (times.size() == 1) return true;
  const double t_end = times.back();
  auto fail = [&](double at, const std::string& why) { return stopAt(at, why); };
  try {
    im.create(t, yv.data());
    im.check(CVodeSetStopTime(im.mem, t_end), "CVodeSetStopTime");
  } catch (const std::exception& e) {
    return fail(t, e.what());
  }
  std::size_t next = 1;
  const double t_eps = endEpsilon(t_end);
  long nst_prev = 0;
  auto collect = [&]() {
    long v = 0;
    CVodeGetNumSteps(im.mem, &v);
    stats_.steps = v;
    CVodeGetNumErrTestFails(im.mem, &v);
    stats_.rejected = v;
    CVodeGetNumNonlinSolvConvFails(im.mem, &v);
    stats_.failed = v;
    CVodeGetNumProjFails(im.mem, &v);
    stats_.failed += v;
    double h = 0.0;
    CVodeGetLastStep(im.mem, &h);
    stats_.h_last = h;
  };
  // one step at a time (its wall time measured), the report times inside it interpolated by
  // CVODE's own polynomial and projected
  while (next < times.size()) {
    if (stats_.steps + stats_.rejected + stats_.failed >= im.opt.max_steps)
      return fail(t, "more than " + std::to_string(im.opt.max_steps) + " steps");
    im.reason.clear();
    const Clock::time_point start = Clock::now();
    double tret = t;
    const int flag = CVode(im.mem, t_end, im.y, &tret, CV_ONE_STEP);
    const double sec = std::chrono::duration<double>(Clock::now() - start).count();
    collect();
    if (flag < 0) return fail(t, im.failure(flag));
    // one step per call (its retries included in its time)
    if (stats_.steps > nst_prev) {
      stats_.step_seconds_max = std::max(stats_.step_seconds_max, sec);
      stats_.step_seconds_total += sec;
      nst_prev = stats_.steps;
    }
    t = tret;
    stats_.t_last = t;
    std::copy(N_VGetArrayPointer(im.y), N_VGetArrayPointer(im.y) + im.n, yv.begin());
    while (next < times.size() && times[next] <= t + t_eps) {
      const double tr = std::min(times[next], t);
      const double* out = N_VGetArrayPointer(im.y);
      if (std::abs(times[next] - t) > t_eps) {
        const int f = CVodeGetDky(im.mem, tr, 0, im.dky);
        if (f < 0) return fail(t, std::string("report time: ") + CVodeGetReturnFlagName(f));
        std::copy(N_VGetArrayPointer(im.dky), N_VGetArrayPointer(im.dky) + im.n, im.proj.begin());
        const StepStatus ps = im.sys.project(times[next], im.proj.data());
        if (ps != StepStatus::ok) return fail(tr, "report time projection: " + im.sys.lastError());
        out = im.proj.data();
      }
      if (!report(times[next], out)) return true;
      ++next;
    }
  }
  return true;
}

}  // namespace skymbd::integrate
