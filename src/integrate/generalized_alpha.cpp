#include "integrate/generalized_alpha.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skymbd::integrate {

namespace {
constexpr int kMaxNewton = 8;
constexpr double kNewtonTol = 0.05;  // of the error tolerance, in the rms norm
}  // namespace

GeneralizedAlpha::GeneralizedAlpha(Integrable& system, IntegratorOptions options, double rho_inf)
    : sys_(system), opt_(std::move(options)), n_(system.stateSize()), nq_(system.secondOrderSize()),
      nc_(system.controlledSize()), np_(system.positionSize()) {
  if (nq_ <= 0 || np_ < nq_ || np_ + nq_ > n_ || !system.hasNewton())
    throw std::invalid_argument("integrator genalpha needs a second-order system with Newton matrices");
  if (!(rho_inf >= 0.0 && rho_inf <= 1.0)) throw std::invalid_argument("genalpha: rho_inf must lie in [0, 1]");
  // the rms norm always: rtol and atol where given, else tol
  rtol_ = opt_.rmsRtol();
  atol_ = opt_.rmsAtol();
  am_ = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
  af_ = rho_inf / (rho_inf + 1.0);
  gamma_ = 0.5 + af_ - am_;
  beta_ = 0.25 * (gamma_ + 0.5) * (gamma_ + 0.5);
  const std::size_t nq = static_cast<std::size_t>(nq_), n = static_cast<std::size_t>(n_);
  a_.assign(nq, 0.0);
  p_ = a1_ = p1_ = r_ = x_ = a_;
  fe_.assign(n - static_cast<std::size_t>(np_) - nq, 0.0);
  if (np_ != nq_) dq_.assign(nq, 0.0);
  y1_.assign(n, 0.0);
  f_ = yr_ = step_y_ = y1_;
}

StepStatus GeneralizedAlpha::initialize(double t, const double* y) {
  ++stats_.rhs_evals;
  const StepStatus s = sys_.rhs(t, y, f_.data());
  if (s != StepStatus::ok) {
    reason_ = sys_.lastError();
    return s;
  }
  std::copy(f_.begin() + np_, f_.begin() + np_ + nq_, a_.begin());
  p_ = a_;
  std::copy(f_.begin() + np_ + nq_, f_.end(), fe_.begin());
  h_setup_ = 0.0;
  return StepStatus::ok;
}

void GeneralizedAlpha::predict(const double* y, double h, const double* a1, double* y1, double* p1) {
  const double* q = y;
  const double* v = y + np_;
  const bool flat = np_ == nq_;  // q' = v: q moved in place (else along the manifold, below)
  for (int i = 0; i < nq_; ++i) {
    p1[i] = ((1.0 - af_) * a1[i] + af_ * a_[i] - am_ * p_[i]) / (1.0 - am_);
    if (flat) y1[i] = q[i] + h * v[i] + h * h * ((0.5 - beta_) * p_[i] + beta_ * p1[i]);
    else dq_[i] = h * v[i] + h * h * ((0.5 - beta_) * p_[i] + beta_ * p1[i]);
    y1[np_ + i] = v[i] + h * ((1.0 - gamma_) * p_[i] + gamma_ * p1[i]);
  }
  if (!flat) {  // the same displacement, along the manifold (Lie group generalized-alpha)
    std::copy(q, q + np_, y1);
    sys_.retract(y1, dq_.data());
  }
}

StepStatus GeneralizedAlpha::attempt(double t, const double* y, double h) {
  const double kappa = (1.0 - af_) / (1.0 - am_);
  const double cq = h * h * beta_ * kappa, cv = h * gamma_ * kappa;
  // the quadratures ride along (trapezoidal rule, from f at the start and the last evaluation)
  const int ne = np_ + nq_;  // the quadratures' first
  for (int i = ne; i < n_; ++i) y1_[i] = y[i] + h * fe_[i - ne];
  for (int pass = 0; pass < 2; ++pass) {
    std::copy(a_.begin(), a_.end(), a1_.begin());  // predictor: a1 = a
    predict(y, h, a1_.data(), y1_.data(), p1_.data());
    bool fresh = false;
    if (h_setup_ == 0.0 || std::abs(h / h_setup_ - 1.0) > 0.2) {
      ++stats_.newton_setups;
      const StepStatus s = sys_.accelerationNewtonSetup(t + h, y1_.data(), cq, cv);
      if (s != StepStatus::ok) {
        reason_ = "Newton matrix: " + sys_.lastError();
        h_setup_ = 0.0;
        return s;
      }
      h_setup_ = h;
      fresh = true;
    }
    double prev = 0.0;
    bool converged = false;
    for (int k = 0; k < kMaxNewton; ++k) {
      ++stats_.rhs_evals;
      const StepStatus s = sys_.rhs(t + h, y1_.data(), f_.data());
      if (s != StepStatus::ok) {
        reason_ = sys_.lastError();
        return s;
      }
      for (int i = 0; i < nq_; ++i) r_[i] = a1_[i] - f_[np_ + i];
      const StepStatus ss = sys_.accelerationNewtonSolve(r_.data(), x_.data());
      if (ss != StepStatus::ok) {
        reason_ = "Newton solve: " + sys_.lastError();
        return ss;
      }
      // the correction's size in q and v against the tolerance
      double dq = 0.0, dv = 0.0;
      for (int i = 0; i < nq_; ++i) {
        a1_[i] -= x_[i];
        const double eq = cq * x_[i] / (atol_ + rtol_ * sys_.positionMagnitude(y1_.data(), i));
        const double ev = cv * x_[i] / (atol_ + rtol_ * std::abs(y1_[np_ + i]));
        dq += eq * eq;
        dv += ev * ev;
      }
      const double d = std::sqrt(std::max(dq, dv) / std::max(1, nq_));
      predict(y, h, a1_.data(), y1_.data(), p1_.data());
      if (!std::isfinite(d)) break;
      if (d <= kNewtonTol) {
        converged = true;
        break;
      }
      if (k > 0 && d > 0.9 * prev) break;  // not contracting
      prev = d;
    }
    if (converged) {
      for (int i = ne; i < n_; ++i) y1_[i] = y[i] + 0.5 * h * (fe_[i - ne] + f_[i]);
      return StepStatus::ok;
    }
    h_setup_ = 0.0;  // set up afresh: at once when this matrix was old, else with a smaller h
    if (fresh) break;
  }
  reason_ = "Newton's iteration on the accelerations does not converge at h = " + number(h);
  return StepStatus::recoverable;
}

double GeneralizedAlpha::errorNorm(const double* y, double h) const {
  // the leading local error of q with the pseudo-accelerations lagging a by (a_m - a_f) h:
  // h^3 a' (beta - gamma / 2 + 1/12) (Zienkiewicz & Xie's beta - 1/6 at rho_inf = 1; 0.091
  // against 0.179 at rho_inf = 0.7, checked on q'' = t^3 / 6 + t)
  const double c = h * h * (beta_ - 0.5 * gamma_ + 1.0 / 12.0);
  double err = 0.0;
  const int nqc = std::min(nq_, nc_);
  for (int i = 0; i < nqc; ++i) {
    const double e = c * (a1_[i] - a_[i]) /
                     (atol_ + rtol_ * std::max(sys_.positionMagnitude(y, i), sys_.positionMagnitude(y1_.data(), i)));
    err += e * e;
  }
  err = std::sqrt(err / std::max(1, nqc));
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(y1_[i])) return -1.0;
  return std::isfinite(err) ? err : -1.0;
}

StepStatus GeneralizedAlpha::step(double t, double* y, double h) {
  const Clock::time_point start = Clock::now();
  error_.clear();
  if (!(step_valid_ && t == step_t_ && std::equal(y, y + n_, step_y_.begin()))) {
    const StepStatus s = initialize(t, y);
    if (s != StepStatus::ok) {
      error_ = reason_;
      return s;
    }
    // a failed step leaves y, a_ and p_ as they were: the next call from the same y goes on
    step_valid_ = true;
    step_t_ = t;
    std::copy(y, y + n_, step_y_.begin());
  }
  StepStatus s = attempt(t, y, h);
  if (s != StepStatus::ok) {
    error_ = reason_;
    return s;
  }
  s = sys_.project(t + h, y1_.data());
  if (s != StepStatus::ok) {
    error_ = "projection: " + sys_.lastError();
    return s;
  }
  std::copy(y1_.begin(), y1_.end(), y);
  std::swap(a_, a1_);
  std::swap(p_, p1_);
  std::copy(f_.begin() + np_ + nq_, f_.end(), fe_.begin());
  std::copy(y1_.begin(), y1_.end(), step_y_.begin());
  step_t_ = t + h;
  step_valid_ = true;
  countStep(h, t + h, std::chrono::duration<double>(Clock::now() - start).count());
  return StepStatus::ok;
}

bool GeneralizedAlpha::integrate(const std::vector<double>& times, std::vector<double>& yv, const Reporter& report) {
  error_.clear();
  stats_ = {};
  step_valid_ = false;
  if (times.empty()) return true;
  double* y = yv.data();
  double t = times.front();
  stats_.t_last = t;
  const double t_start = t, t_end = times.back();
  auto fail = [&](const std::string& why) { return stopAt(t, why); };
  if (!report(t, y)) return true;
  if (times.size() == 1) return true;
  const bool fixed = opt_.fixed_step > 0.0;
  if (initialize(t, y) != StepStatus::ok) return fail("cannot evaluate the initial accelerations: " + reason_);
  double h = fixed ? opt_.fixed_step : opt_.h_initial > 0.0 ? opt_.h_initial : std::min(1e-3, 0.01 * (t_end - t));
  if (!fixed && opt_.h_max > 0.0) h = std::min(h, opt_.h_max);
  std::size_t next = 1;
  const double t_eps = endEpsilon(t_end);
  Clock::time_point step_start = Clock::now();
  auto failed = [&](const std::string& why) { return recover(t, h, 0.25, opt_, why); };
  while (next < times.size()) {
    if (stats_.steps + stats_.rejected + stats_.failed >= opt_.max_steps)
      return fail("more than " + std::to_string(opt_.max_steps) + " steps");
    const double t_new = stepEnd(t, h, t_start, t_end, opt_.fixed_step);
    const StepStatus s = attempt(t, y, h);
    if (s == StepStatus::fatal) return fail(reason_);
    if (s != StepStatus::ok) {
      if (!failed(reason_)) return false;
      continue;
    }
    double err = 0.0;
    if (!fixed) {
      err = errorNorm(y, h);
      if (err < 0.0) {
        if (!failed("the state or its derivative is not finite (the model's numbers overflow)")) return false;
        continue;
      }
      if (err > 1.0) {
        ++stats_.rejected;
        h *= std::max(0.2, 0.9 * std::pow(err, -1.0 / 3.0));
        if (h < opt_.h_min)
          return fail("step size below the minimum " + number(opt_.h_min) + ": the error test keeps failing (error " + number(err) + ")");
        continue;
      }
    }
    const StepStatus ps = sys_.project(t_new, y1_.data());
    if (ps == StepStatus::fatal) return fail(sys_.lastError());
    if (ps != StepStatus::ok) {
      if (!failed("projection: " + sys_.lastError())) return false;
      continue;
    }
    const double sec = std::chrono::duration<double>(Clock::now() - step_start).count();
    // report times inside (t, t_new]: cubic Hermite of q (q, v) and of v (v, a), projected
    bool side_failed = false;
    while (next < times.size() && times[next] <= t_new + t_eps) {
      const double tr = times[next];
      if (std::abs(tr - t_new) <= t_eps) {
        if (!report(tr, y1_.data())) return true;
      } else {
        const double th = (tr - t) / h;
        const double h00 = (1.0 + 2.0 * th) * (1.0 - th) * (1.0 - th), h10 = th * (1.0 - th) * (1.0 - th);
        const double h01 = th * th * (3.0 - 2.0 * th), h11 = th * th * (th - 1.0);
        if (np_ == nq_) {
          for (int i = 0; i < nq_; ++i) {
            yr_[i] = h00 * y[i] + h10 * h * y[nq_ + i] + h01 * y1_[i] + h11 * h * y1_[nq_ + i];
            yr_[nq_ + i] = h00 * y[nq_ + i] + h10 * h * a_[i] + h01 * y1_[nq_ + i] + h11 * h * a1_[i];
          }
        } else {
          // on the manifold: the same Hermite cubic of the displacement from q (0 at th = 0,
          // the step's dq_ at th = 1), then moved along it; the report's projection follows
          for (int i = 0; i < nq_; ++i) {
            x_[i] = h10 * h * y[np_ + i] + h01 * dq_[i] + h11 * h * y1_[np_ + i];
            yr_[np_ + i] = h00 * y[np_ + i] + h10 * h * a_[i] + h01 * y1_[np_ + i] + h11 * h * a1_[i];
          }
          std::copy(y, y + np_, yr_.begin());
          sys_.retract(yr_.data(), x_.data());
        }
        for (int i = np_ + nq_; i < n_; ++i) yr_[i] = (1.0 - th) * y[i] + th * y1_[i];
        const StepStatus rs = sys_.project(tr, yr_.data());
        if (rs == StepStatus::fatal) return fail("report time projection: " + sys_.lastError());
        if (rs != StepStatus::ok) {
          side_failed = true;
          reason_ = "report time projection: " + sys_.lastError();
          break;
        }
        if (!report(tr, yr_.data())) return true;
      }
      ++next;
    }
    if (side_failed) {
      if (!failed(reason_)) return false;
      continue;
    }
    std::copy(y1_.begin(), y1_.end(), yv.begin());
    std::swap(a_, a1_);
    std::swap(p_, p1_);
    std::copy(f_.begin() + np_ + nq_, f_.end(), fe_.begin());
    t = t_new;
    countStep(h, t, sec);
    if (!fixed) {
      double fac = err == 0.0 ? 2.0 : std::clamp(0.9 * std::pow(err, -1.0 / 3.0), 0.2, 2.0);
      if (fac >= 1.0 && fac < 1.2) fac = 1.0;  // keep h, and with it the Newton matrix
      h *= fac;
      if (opt_.h_max > 0.0) h = std::min(h, opt_.h_max);
    }
    step_start = Clock::now();
  }
  return true;
}

}  // namespace skymbd::integrate
