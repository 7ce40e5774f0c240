// A pendulum built in code (a uniform rod of length L pinned at one end), run by skymbd, its
// period measured from the zero crossings of its swing; small swings: T = 2 pi sqrt(2 L / (3 g)).
#include <skymbd/skymbd.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace skymbd;
  const double L = 1.0, m = 2.0, g = 9.81, swing = 0.05;  // [m], [kg], [m/s^2], [rad] from hanging
  Model model;
  model.name = "pendulum";
  model.gravity = Vec2(0.0, -g);
  Body rod;
  rod.name = "rod";
  rod.mass = m;
  rod.inertia = m * L * L / 12.0;
  rod.angle = -M_PI / 2 + swing;  // along the rod from the pin to its free end
  rod.position = Vec2(0.5 * L * std::cos(rod.angle), 0.5 * L * std::sin(rod.angle));
  model.bodies.push_back(rod);
  Joint pin;
  pin.name = "pin";
  pin.type = JointType::revolute;
  pin.body_i = kGround;
  pin.body_j = 0;
  pin.point_j = Vec2(-0.5 * L, 0.0);
  model.joints.push_back(pin);
  model.validate();

  const System sys(model);
  auto solver = makeLinearSolver("proposed");
  solver->analyze(sys);
  SimulationOptions options;
  options.t_end = 10.0;
  options.report_step = 1e-3;
  options.error_norm = ErrorNorm::rms;
  options.rtol = options.atol = 1e-10;
  options.integrator = "dopri5";
  Simulation sim(sys, *solver, options);
  // the times the angle crosses its middle going up, interpolated between reports
  double last_t = 0.0, last_a = 0.0, first = -1.0, latest = -1.0;
  int crossings = 0;
  const SimulationResult r = sim.run([&](double t, const double* q, const double*, const double*, const double*) {
    const double a = q[2] + M_PI / 2;
    if (t > 0.0 && last_a < 0.0 && a >= 0.0) {
      const double tc = last_t + (t - last_t) * (-last_a) / (a - last_a);
      if (first < 0.0) first = tc;
      latest = tc;
      ++crossings;
    }
    last_t = t;
    last_a = a;
    return true;
  });
  if (!r.ok || crossings < 2) {
    std::fprintf(stderr, "pendulum: %s\n", r.ok ? "too few swings" : r.error.c_str());
    return 1;
  }
  const double period = (latest - first) / (crossings - 1);
  const double exact = 2 * M_PI * std::sqrt(2 * L / (3 * g)) * (1 + swing * swing / 16);  // + amplitude term
  std::printf("period %.9f s (small-swing theory %.9f s), %d swings\n", period, exact, crossings - 1);
  return std::abs(period - exact) < 1e-5 * exact ? 0 : 1;
}
