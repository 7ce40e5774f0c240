#include "integrate/explicit_rk.hpp"


#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skymbd {

namespace {

constexpr double kSafety = 0.9, kShrinkMin = 0.2, kGrowMax = 5.0, kPiGrowMax = 10.0;

// into = y + h (c_0 k_0 + ... + c_{M-1} k_{M-1}), or the sum alone where y is nullptr, in one
// pass over the components, the products summed in that order (the bits of M passes that each
// add one term); into aliases none of them
template <int M>
void combineTerms(const double* const* k, const double* c, const double* y, double h, double* __restrict into,
                  int n) {
  const double* __restrict kk[M];
  double cc[M];
  for (int j = 0; j < M; ++j) kk[j] = k[j], cc[j] = c[j];
  auto sum = [&](int m) {
    double s = cc[0] * kk[0][m];
    for (int j = 1; j < M; ++j) s += cc[j] * kk[j][m];
    return s;
  };
  if (y)
    for (int m = 0; m < n; ++m) into[m] = y[m] + h * sum(m);
  else
    for (int m = 0; m < n; ++m) into[m] = sum(m);
}

// the same over the nonzero c_j of c[0, count) (j ascending), for any count up to kMaxStages
void combine(const std::vector<double>* stages, const double* c, int count, const double* y, double h, double* into,
             int n) {
  const double* k[integrate::kMaxStages];
  double nz[integrate::kMaxStages];
  int m = 0;
  for (int j = 0; j < count; ++j)
    if (c[j] != 0.0) k[m] = stages[j].data(), nz[m++] = c[j];
  switch (m) {
    case 0:
      if (y) std::copy(y, y + n, into);
      else std::fill(into, into + n, 0.0);
      break;
    case 1: combineTerms<1>(k, nz, y, h, into, n); break;
    case 2: combineTerms<2>(k, nz, y, h, into, n); break;
    case 3: combineTerms<3>(k, nz, y, h, into, n); break;
    case 4: combineTerms<4>(k, nz, y, h, into, n); break;
    case 5: combineTerms<5>(k, nz, y, h, into, n); break;
    case 6: combineTerms<6>(k, nz, y, h, into, n); break;
    default: combineTerms<7>(k, nz, y, h, into, n); break;
  }
}

}  // namespace

namespace integrate {

ExplicitRungeKutta::ExplicitRungeKutta(Integrable& system, const ButcherTable& table, IntegratorOptions options)
    : sys_(system), tab_(table), opt_(std::move(options)), n_(system.stateSize()), nc_(system.controlledSize()) {
  rtol_ = opt_.rmsRtol();
  atol_ = opt_.rmsAtol();
  // the step control's exponent 1/k: k = (embedded order) + 1, one less for the error per unit step
  const int k = std::max(1, tab_.embedded_order + 1 - (opt_.norm == ErrorNorm::paper && opt_.per_unit_step ? 1 : 0));
  exp_ = 1.0 / k;
  pi_ = opt_.control == StepControl::pi || (opt_.control == StepControl::automatic && tab_.pi_control);
  // Gustafsson's PI control as in Hairer's DOPRI5: beta = 0.04 at k = 5, alpha = 1/k - 0.75 beta
  beta_ = 0.2 * exp_;
  alpha_ = exp_ - 0.75 * beta_;
  for (int s = 0; s < tab_.stages; ++s) k_[s].assign(static_cast<std::size_t>(n_), 0.0);
  if (tab_.fsal) fsal_.assign(static_cast<std::size_t>(n_), 0.0), step_y_.assign(static_cast<std::size_t>(n_), 0.0);
  tmp_.assign(static_cast<std::size_t>(n_), 0.0);
  ynew_ = yside_ = tmp_;
}

bool ExplicitRungeKutta::eval(double t, const double* y, double* k) {
  ++stats_.rhs_evals;
  last_status_ = sys_.rhs(t, y, k);
  if (last_status_ != StepStatus::ok) reason_ = sys_.lastError();
  return last_status_ == StepStatus::ok;
}

bool ExplicitRungeKutta::stages(double t, const double* y, double h, double* out, bool have_k1) {
  const int n = n_, s = tab_.stages;
  double* w = tmp_.data();
  failed_stage_ = 0;
  if (!have_k1 && !eval(t, y, k_[0].data())) return false;
  for (int i = 1; i < s; ++i) {
    failed_stage_ = i;
    combine(k_, tab_.a[static_cast<std::size_t>(i)].data(), i, y, h, w, n);
    // FSAL: the last stage is at the step's end, whose solution is this very w
    if (!eval(t + tab_.c[i] * h, w, k_[i].data())) return false;
    if (tab_.fsal && i == s - 1) {
      std::copy(w, w + n, out);
      return true;
    }
  }
  combine(k_, tab_.b.data(), s, y, h, out, n);
  return true;
}

double ExplicitRungeKutta::errorNorm(const double* y, const double* out, double h) {
  // quadratures outside the error control: only required to stay finite
  for (int i = nc_; i < n_; ++i)
    if (!std::isfinite(out[i])) return -1.0;
  // the estimate sum_j e_j k_j over the controlled components into tmp_ (free after stages()),
  // in one pass; then the norm of h times it
  double* e = tmp_.data();
  combine(k_, tab_.e.data(), tab_.stages, nullptr, 0.0, e, nc_);
  double err = 0.0;
  if (opt_.norm == ErrorNorm::paper) {
    for (int i = 0; i < nc_; ++i) {
      const double ymax = std::max(std::abs(y[i]), std::abs(out[i]));
      err = std::max(err, std::abs(e[i] * h) / (opt_.tol * std::max(1.0, ymax)));
    }
    // error per unit step: the local error measured per second of simulated time
    if (opt_.per_unit_step) err /= std::min(1.0, h);
  } else {
    for (int i = 0; i < nc_; ++i) {
      const double ymax = std::max(std::abs(y[i]), std::abs(out[i]));
      const double r = e[i] * h / (atol_ + rtol_ * ymax);
      err += r * r;
    }
    err = std::sqrt(err / std::max(1, nc_));
  }
  return std::isfinite(err) ? err : -1.0;
}

void ExplicitRungeKutta::dense(const double* y, double h, double theta, double* out) const {
  double w[kMaxStages];
  tab_.dense(theta, w);
  for (int i = 0; i < n_; ++i) {
    double sum = 0.0;
    for (int j = 0; j < tab_.stages; ++j) sum += w[j] * k_[j][i];
    out[i] = y[i] + h * sum;
  }
}

double ExplicitRungeKutta::initialStep(double t, const double* y) {
  // Hairer, Nørsett & Wanner, Solving ODEs I, II.4; f(t, y) lands in k_[0]
  double* f0 = k_[0].data();
  auto scale = [&](int i) {
    return opt_.norm == ErrorNorm::paper ? opt_.tol * (1.0 + std::abs(y[i])) : atol_ + rtol_ * std::abs(y[i]);
  };
  double dy = 0.0, df = 0.0;
  for (int i = 0; i < nc_; ++i) {
    const double sc = scale(i);
    dy += (y[i] / sc) * (y[i] / sc);
    df += (f0[i] / sc) * (f0[i] / sc);
  }
  dy = std::sqrt(dy / std::max(1, nc_));
  df = std::sqrt(df / std::max(1, nc_));
  const double h0 = (dy < 1e-5 || df < 1e-5) ? 1e-6 : 0.01 * dy / df;
  for (int i = 0; i < n_; ++i) tmp_[i] = y[i] + h0 * f0[i];
  double* f1 = k_[1].data();
  ++stats_.rhs_evals;
  double d2 = 0.0;
  if (sys_.rhs(t + h0, tmp_.data(), f1) == StepStatus::ok) {
    for (int i = 0; i < nc_; ++i) {
      const double sc = scale(i);
      d2 += ((f1[i] - f0[i]) / sc) * ((f1[i] - f0[i]) / sc);
    }
    d2 = std::sqrt(d2 / std::max(1, nc_)) / h0;
  }
  const double dmax = std::max(df, d2);
  const double h1 = dmax <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dmax, 1.0 / (tab_.order + 1));
  return std::min(100.0 * h0, h1);
}

StepStatus ExplicitRungeKutta::step(double t, double* y, double h) {
  const Clock::time_point start = Clock::now();
  error_.clear();
  // FSAL: the last stage of the previous step is this one's first when y is what it returned
  // (as integrate() does with fixed steps; a caller who changed y gets f evaluated afresh)
  const bool have_k1 = step_fsal_ && t == step_t_ && std::equal(y, y + n_, step_y_.begin());
  step_fsal_ = false;
  if (!stages(t, y, h, ynew_.data(), have_k1)) {
    error_ = reason_;
    return last_status_;
  }
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(ynew_[i])) {
      error_ = "the state or its derivative is not finite (the model's numbers overflow)";
      return StepStatus::recoverable;
    }
  const StepStatus ps = sys_.project(t + h, ynew_.data());
  if (ps != StepStatus::ok) {
    error_ = "projection: " + sys_.lastError();
    return ps;
  }
  std::copy(ynew_.begin(), ynew_.end(), y);
  if (tab_.fsal && opt_.reuse_fsal) {
    std::swap(k_[0], k_[tab_.stages - 1]);
    std::copy(ynew_.begin(), ynew_.end(), step_y_.begin());
    step_t_ = t + h;
    step_fsal_ = true;
  }
  countStep(h, t + h, std::chrono::duration<double>(Clock::now() - start).count());
  return StepStatus::ok;
}

bool ExplicitRungeKutta::integrate(const std::vector<double>& times, std::vector<double>& yv, const Reporter& report) {
  error_.clear();
  stats_ = {};
  step_fsal_ = false;  // the stages are this run's from here on
  if (times.empty()) return true;
  double* y = yv.data();
  double t = times.front();
  stats_.t_last = t;
  const double t_start = t, t_end = times.back();
  if (!report(t, y)) return true;
  if (times.size() == 1) return true;
  const bool fixed = opt_.fixed_step > 0.0;
  const bool use_dense = tab_.dense && opt_.dense_output;

  bool have_k1 = false;  // k_[0] = f(t, y) of the current accepted state
  double h = fixed ? opt_.fixed_step : opt_.h_initial;
  if (!(h > 0.0)) {
    if (!eval(t, y, k_[0].data())) return stopAt(t, "cannot evaluate the initial derivative: " + reason());
    have_k1 = true;
    h = initialStep(t, y);
  }
  if (!fixed && opt_.h_max > 0.0) h = std::min(h, opt_.h_max);

  std::size_t next = 1;
  const double t_eps = endEpsilon(t_end);
  double err_prev = 1e-4;   // PI control: the last accepted error
  bool after_reject = false;
  Clock::time_point step_start = Clock::now();
  auto failed = [&](const std::string& why) {  // a recoverable failure: halve h, or give up
    after_reject = true;
    return recover(t, h, 0.5, opt_, why);
  };
  while (next < times.size()) {
    if (stats_.steps + stats_.rejected + stats_.failed >= opt_.max_steps)
      return stopAt(t, "more than " + std::to_string(opt_.max_steps) + " steps");
    const double t_new = stepEnd(t, h, t_start, t_end, opt_.fixed_step);
    if (!stages(t, y, h, ynew_.data(), have_k1)) {
      if (last_status_ == StepStatus::fatal) return stopAt(t, reason_);
      // k_[0] = f(t, y) stands unless its own evaluation failed
      have_k1 = have_k1 || failed_stage_ > 0;
      if (!failed(reason())) return false;
      continue;
    }
    have_k1 = true;
    double err = 0.0;
    if (!fixed) {
      err = errorNorm(y, ynew_.data(), h);
      if (err < 0.0) {
        reason_ = "the state or its derivative is not finite (the model's numbers overflow)";
        if (!failed(reason_)) return false;
        continue;
      }
      if (err > 1.0) {
        ++stats_.rejected;
        h *= std::max(kShrinkMin, kSafety * std::pow(err, -(pi_ ? alpha_ : exp_)));
        after_reject = true;
        if (h < opt_.h_min)
          return stopAt(t, "step size below the minimum " + number(opt_.h_min) + ": the error test keeps failing (error " +
                             number(err) + ")");
        continue;
      }
    } else {
      for (int i = 0; i < n_; ++i)
        if (!std::isfinite(ynew_[i])) return stopAt(t, "the state or its derivative is not finite (the model's numbers overflow)");
    }
    const StepStatus ps = sys_.project(t_new, ynew_.data());
    if (ps != StepStatus::ok) {
      reason_ = "projection: " + sys_.lastError();
      if (ps == StepStatus::fatal) return stopAt(t, sys_.lastError());
      if (!failed(reason_)) return false;
      continue;
    }
    const double sec = std::chrono::duration<double>(Clock::now() - step_start).count();
    const int last = tab_.stages - 1;
    // FSAL: f at the step's end kept from the side steps below, which overwrite the stages
    if (tab_.fsal && opt_.reuse_fsal && !use_dense) std::swap(fsal_, k_[last]);
    // report times inside (t, t_new]: by the continuous extension, or by a separate step from
    // (t, y); a failed projection (or side step) there rejects the main step (the reports
    // before it stay valid: the retry starts from the same accepted state)
    bool side_failed = false;
    while (next < times.size() && times[next] <= t_new + t_eps) {
      const double tr = times[next];
      if (std::abs(tr - t_new) <= t_eps) {
        if (!report(tr, ynew_.data())) return true;
      } else {
        bool ok = true;
        if (use_dense) {
          dense(y, h, (tr - t) / h, yside_.data());
        } else {
          ok = stages(t, y, tr - t, yside_.data(), false);
          if (!ok && last_status_ == StepStatus::fatal) return stopAt(t, "report step: " + reason_);
          if (!ok) reason_ = "report step: " + reason_;
        }
        const StepStatus ss = ok ? sys_.project(tr, yside_.data()) : StepStatus::recoverable;
        if (ok && ss != StepStatus::ok) reason_ = "report step projection: " + sys_.lastError();
        if (ss == StepStatus::fatal) return stopAt(t, "report step projection: " + sys_.lastError());
        if (ss != StepStatus::ok) {
          side_failed = true;
          break;
        }
        if (!report(tr, yside_.data())) return true;
      }
      ++next;
    }
    if (side_failed) {
      // the stages stand where the reports came from the continuous extension; side steps
      // overwrote them
      have_k1 = use_dense;
      if (!failed(reason())) return false;
      continue;
    }
    // accepted: the FSAL stage (f at the unprojected end) becomes the next step's first, unless
    // it is evaluated afresh at the projected state
    have_k1 = tab_.fsal && opt_.reuse_fsal;
    if (have_k1) std::swap(k_[0], use_dense ? k_[last] : fsal_);
    std::copy(ynew_.begin(), ynew_.end(), yv.begin());
    t = t_new;
    countStep(h, t, sec);
    if (!fixed) {
      double grow;
      if (pi_) {
        grow = err == 0.0 ? kPiGrowMax
                          : std::clamp(kSafety * std::pow(err, -alpha_) * std::pow(err_prev, beta_), kShrinkMin, kPiGrowMax);
        if (after_reject) grow = std::min(grow, 1.0);
        err_prev = std::max(err, 1e-4);
      } else {
        grow = err == 0.0 ? kGrowMax : std::min(kGrowMax, std::max(kShrinkMin, kSafety * std::pow(err, -exp_)));
      }
      after_reject = false;
      h *= grow;
      if (opt_.h_max > 0.0) h = std::min(h, opt_.h_max);
    }
    step_start = Clock::now();
  }
  return true;
}

}  // namespace integrate
}  // namespace skymbd
