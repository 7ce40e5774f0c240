#include "integrate/integrator.hpp"

#include "integrate/bdf.hpp"
#include "integrate/explicit_rk.hpp"
#include "integrate/generalized_alpha.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skymbd {

std::vector<std::string> integratorNames() {
  std::vector<std::string> names;
  for (const char* n : kIntegratorNames) names.emplace_back(n);
  return names;
}

ErrorNorm errorNormByName(std::string_view name) {
  if (name == "paper") return ErrorNorm::paper;
  if (name == "rms") return ErrorNorm::rms;
  throw std::invalid_argument("unknown error norm '" + std::string(name) + "' (paper, rms)");
}

const char* errorNormName(ErrorNorm norm) { return norm == ErrorNorm::rms ? "rms" : "paper"; }

std::unique_ptr<Integrator> makeIntegrator(Integrable& system, const IntegratorOptions& options) {
  auto inRange = [](double v) { return v > 0.0 && v < 1.0; };
  if (!inRange(options.tol) || !(options.rtol == 0.0 || inRange(options.rtol)) ||
      !(options.atol == 0.0 || inRange(options.atol)))
    throw std::invalid_argument("integrator tolerances must lie in (0, 1) (rtol, atol: or 0 for the default)");
  if (!(options.fixed_step >= 0.0) || !std::isfinite(options.fixed_step))
    throw std::invalid_argument("the fixed step must be positive (or 0: adaptive)");
  if (options.method == "bdf") return std::make_unique<integrate::CvodeBdf>(system, options);
  if (options.method == "genalpha" || options.method == "implicit")
    return std::make_unique<integrate::GeneralizedAlpha>(system, options);
  const integrate::ButcherTable* t = integrate::butcherTable(options.method.c_str());
  if (!t) {
    std::string names;
    for (const std::string& n : integratorNames()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown integrator '" + options.method + "' (" + names + ")");
  }
  if ((t->embedded_order == 0 || needsFixedStep(options.method)) && !(options.fixed_step > 0.0))
    throw std::invalid_argument("integrator " + options.method +
                                " has no error estimate: it needs a fixed step (--fixed-step H)");
  return std::make_unique<integrate::ExplicitRungeKutta>(system, *t, options);
}

bool Integrator::stopAt(double t, const std::string& why) {
  std::ostringstream os;
  os << "integration stopped at t = " << t << ": " << why;
  error_ = os.str();
  return false;
}

double Integrator::endEpsilon(double t_end) { return 1e-12 * std::max(1.0, std::abs(t_end)); }

double Integrator::stepEnd(double t, double& h, double t_start, double t_end, double fixed_step) const {
  const double t_eps = endEpsilon(t_end);
  double t_new;
  if (fixed_step > 0.0) {
    t_new = t_start + static_cast<double>(stats_.steps + 1) * fixed_step;
    if (t_new >= t_end - t_eps) t_new = t_end;
    h = t_new - t;
  } else {
    if (t + h >= t_end - t_eps) h = t_end - t;
    t_new = (h == t_end - t) ? t_end : t + h;
  }
  return t_new;
}

bool Integrator::recover(double t, double& h, double cut, const IntegratorOptions& opt, const std::string& why) {
  ++stats_.failed;
  if (opt.fixed_step > 0.0) return stopAt(t, "the fixed step " + number(opt.fixed_step) + " failed: " + why);
  h *= cut;
  if (h < opt.h_min) return stopAt(t, "step size below the minimum " + number(opt.h_min) + ": " + why);
  return true;
}

void Integrator::countStep(double h, double t_end, double seconds) {
  ++stats_.steps;
  stats_.h_last = h;
  stats_.t_last = t_end;
  stats_.step_seconds_max = std::max(stats_.step_seconds_max, seconds);
  stats_.step_seconds_total += seconds;
}

std::string Integrator::number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace skymbd
