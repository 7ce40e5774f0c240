#include "integrate/rkf45.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace skymbd {

namespace {

// Fehlberg 4(5) tableau (Fehlberg 1969)
constexpr double c2 = 1.0 / 4, c3 = 3.0 / 8, c4 = 12.0 / 13, c5 = 1.0, c6 = 1.0 / 2;
constexpr double a21 = 1.0 / 4;
constexpr double a31 = 3.0 / 32, a32 = 9.0 / 32;
constexpr double a41 = 1932.0 / 2197, a42 = -7200.0 / 2197, a43 = 7296.0 / 2197;
constexpr double a51 = 439.0 / 216, a52 = -8.0, a53 = 3680.0 / 513, a54 = -845.0 / 4104;
constexpr double a61 = -8.0 / 27, a62 = 2.0, a63 = -3544.0 / 2565, a64 = 1859.0 / 4104, a65 = -11.0 / 40;
// 5th-order weights (propagated) and 4th-order weights (embedded)
constexpr double b1 = 16.0 / 135, b3 = 6656.0 / 12825, b4 = 28561.0 / 56430, b5 = -9.0 / 50, b6 = 2.0 / 55;
constexpr double d1 = 25.0 / 216, d3 = 1408.0 / 2565, d4 = 2197.0 / 4104, d5 = -1.0 / 5;
// error weights: b - d
constexpr double e1 = b1 - d1, e3 = b3 - d3, e4 = b4 - d4, e5 = b5 - d5, e6 = b6;

constexpr double kSafety = 0.9, kShrinkMin = 0.2, kGrowMax = 5.0;

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

Rkf45::Rkf45(Integrable& system, Rkf45Options options)
    : sys_(system), opt_(options), n_(system.stateSize()), nc_(system.controlledSize()), order_exp_(options.per_unit_step ? 0.25 : 0.2) {
  for (auto& k : k_) k.assign(static_cast<std::size_t>(n_), 0.0);
  tmp_.assign(static_cast<std::size_t>(n_), 0.0);
  ynew_ = yside_ = err_ = tmp_;
}

double Rkf45::attempt(double t, const double* y, double h, double* out) {
  const int n = n_;
  double* k1 = k_[0].data();
  double* k2 = k_[1].data();
  double* k3 = k_[2].data();
  double* k4 = k_[3].data();
  double* k5 = k_[4].data();
  double* k6 = k_[5].data();
  double* w = tmp_.data();
  auto eval = [&](double tt, const double* yy, double* kk) {
    ++stats_.rhs_evals;
    last_status_ = sys_.rhs(tt, yy, kk);
    if (last_status_ != StepStatus::ok) reason_ = sys_.lastError();
    return last_status_ == StepStatus::ok;
  };
  if (!eval(t, y, k1)) return -1.0;
  for (int i = 0; i < n; ++i) w[i] = y[i] + h * a21 * k1[i];
  if (!eval(t + c2 * h, w, k2)) return -1.0;
  for (int i = 0; i < n; ++i) w[i] = y[i] + h * (a31 * k1[i] + a32 * k2[i]);
  if (!eval(t + c3 * h, w, k3)) return -1.0;
  for (int i = 0; i < n; ++i) w[i] = y[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
  if (!eval(t + c4 * h, w, k4)) return -1.0;
  for (int i = 0; i < n; ++i) w[i] = y[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
  if (!eval(t + c5 * h, w, k5)) return -1.0;
  for (int i = 0; i < n; ++i) w[i] = y[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
  if (!eval(t + c6 * h, w, k6)) return -1.0;
  double err = 0.0;
  for (int i = 0; i < n; ++i) {
    out[i] = y[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
    if (i >= nc_) {
      // quadratures outside the error control: only required to stay finite
      if (!std::isfinite(out[i])) err = HUGE_VAL;
      continue;
    }
    const double e = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i]);
    const double sc = opt_.tol * std::max(1.0, std::max(std::abs(y[i]), std::abs(out[i])));
    err = std::max(err, std::abs(e) / sc);
  }
  // error per unit step: the local error measured per second of simulated time
  if (opt_.per_unit_step) err /= std::min(1.0, h);
  if (!std::isfinite(err)) {
    last_status_ = StepStatus::recoverable;
    reason_ = "the state or its derivative is not finite (the model's numbers overflow)";
    return -1.0;
  }
  return err;
}

bool Rkf45::integrate(const std::vector<double>& times, std::vector<double>& yv, const Reporter& report) {
  error_.clear();
  stats_ = {};
  if (times.empty()) return true;
  double* y = yv.data();
  double t = times.front();
  stats_.t_last = t;
  const double t_end = times.back();
  if (!report(t, y)) return true;
  if (times.size() == 1) return true;

  // starting step (Hairer, Norsett & Wanner, Solving ODEs I, II.4)
  double h = opt_.h_initial;
  if (h <= 0.0) {
    double* f0 = k_[0].data();
    ++stats_.rhs_evals;
    if (sys_.rhs(t, y, f0) != StepStatus::ok) {
      error_ = "cannot evaluate the initial derivative: " + sys_.lastError();
      return false;
    }
    double dy = 0.0, df = 0.0;
    for (int i = 0; i < nc_; ++i) {
      const double sc = opt_.tol * (1.0 + std::abs(y[i]));
      dy += (y[i] / sc) * (y[i] / sc);
      df += (f0[i] / sc) * (f0[i] / sc);
    }
    dy = std::sqrt(dy / nc_);
    df = std::sqrt(df / nc_);
    const double h0 = (dy < 1e-5 || df < 1e-5) ? 1e-6 : 0.01 * dy / df;
    for (int i = 0; i < n_; ++i) tmp_[i] = y[i] + h0 * f0[i];
    double* f1 = k_[1].data();
    ++stats_.rhs_evals;
    double d2 = 0.0;
    if (sys_.rhs(t + h0, tmp_.data(), f1) == StepStatus::ok) {
      for (int i = 0; i < nc_; ++i) {
        const double sc = opt_.tol * (1.0 + std::abs(y[i]));
        d2 += ((f1[i] - f0[i]) / sc) * ((f1[i] - f0[i]) / sc);
      }
      d2 = std::sqrt(d2 / nc_) / h0;
    }
    const double dmax = std::max(df, d2);
    const double h1 = dmax <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dmax, 1.0 / 5.0);
    h = std::min(100.0 * h0, h1);
  }
  if (opt_.h_max > 0.0) h = std::min(h, opt_.h_max);

  std::size_t next = 1;
  const double t_eps = 1e-12 * std::max(1.0, std::abs(t_end));
  auto fail = [&](const std::string& why) {
    std::ostringstream os;
    os << "integration stopped at t = " << t << ": " << why;
    error_ = os.str();
    return false;
  };
  while (next < times.size()) {
    if (stats_.steps + stats_.rejected + stats_.failed >= opt_.max_steps)
      return fail("more than " + std::to_string(opt_.max_steps) + " steps");
    if (t + h >= t_end - t_eps) h = t_end - t;  // land on the end, never past it
    const double err = attempt(t, y, h, ynew_.data());
    if (err < 0.0) {
      if (last_status_ == StepStatus::fatal) return fail(sys_.lastError());
      ++stats_.failed;
      h *= 0.5;
      if (h < opt_.h_min) return fail("step size below the minimum " + num(opt_.h_min) + ": " + reason());
      continue;
    }
    if (err > 1.0) {
      ++stats_.rejected;
      h *= std::max(kShrinkMin, kSafety * std::pow(err, -order_exp_));
      if (h < opt_.h_min)
        return fail("step size below the minimum " + num(opt_.h_min) + ": the error test keeps failing (error " + num(err) + ")");
      continue;
    }
    const double t_new = (h == t_end - t) ? t_end : t + h;
    const StepStatus ps = sys_.project(t_new, ynew_.data());
    if (ps != StepStatus::ok) reason_ = "projection: " + sys_.lastError();
    if (ps != StepStatus::ok) {
      if (ps == StepStatus::fatal) return fail(sys_.lastError());
      ++stats_.failed;
      h *= 0.5;
      if (h < opt_.h_min) return fail("step size below the minimum " + num(opt_.h_min) + ": " + reason());
      continue;
    }
    // report times inside (t, t_new]; a failed side step to one rejects the main step (the
    // reports before it stay valid: the retry starts from the same accepted state)
    bool side_failed = false;
    while (next < times.size() && times[next] <= t_new + t_eps) {
      const double tr = times[next];
      if (std::abs(tr - t_new) <= t_eps) {
        if (!report(tr, ynew_.data())) return true;
      } else {
        const double es = attempt(t, y, tr - t, yside_.data());
        if (es < 0.0 && last_status_ == StepStatus::fatal) return fail("report step: " + sys_.lastError());
        const StepStatus ss = es < 0.0 ? StepStatus::recoverable : sys_.project(tr, yside_.data());
        if (es >= 0.0 && ss != StepStatus::ok) reason_ = "report step projection: " + sys_.lastError();
        if (ss == StepStatus::fatal) return fail("report step projection: " + sys_.lastError());
        if (ss != StepStatus::ok) {
          side_failed = true;
          break;
        }
        if (!report(tr, yside_.data())) return true;
      }
      ++next;
    }
    if (side_failed) {
      ++stats_.failed;
      h *= 0.5;
      if (h < opt_.h_min) return fail("step size below the minimum " + num(opt_.h_min) + ": " + reason());
      continue;
    }
    std::copy(ynew_.begin(), ynew_.end(), yv.begin());
    t = t_new;
    ++stats_.steps;
    stats_.h_last = h;
    stats_.t_last = t;
    const double grow = err == 0.0 ? kGrowMax : std::min(kGrowMax, std::max(kShrinkMin, kSafety * std::pow(err, -order_exp_)));
    h *= grow;
    if (opt_.h_max > 0.0) h = std::min(h, opt_.h_max);
  }
  return true;
}

}  // namespace skymbd
