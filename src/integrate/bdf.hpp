// SUNDIALS CVODE's BDF (variable order 1-5, variable step) with the Integrable's Newton matrix
// and its projection after every step, for stiff models at tight tolerances (issue 10). Report
// times by CVODE's interpolating polynomial, projected; a projection that fails there stops the
// run (the explicit methods and genalpha retry with a smaller step).
#pragma once

#include "integrate/integrator.hpp"

#include <chrono>
#include <memory>

namespace skymbd::integrate {

class CvodeBdf final : public Integrator {
 public:
  CvodeBdf(Integrable& system, IntegratorOptions options);
  ~CvodeBdf() override;

  bool integrate(const std::vector<double>& times, std::vector<double>& y, const Reporter& report) override;
  /// Not offered: BDF is a multistep method; fixed steps are the explicit methods' (fatal).
  StepStatus step(double t, double* y, double h) override;
  std::string name() const override { return "bdf"; }
  int order() const override { return 5; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace skymbd::integrate
