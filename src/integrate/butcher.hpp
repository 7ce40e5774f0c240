// Explicit Runge–Kutta methods as data: Butcher tables with their embedded error weights and
// continuous extensions. ExplicitRungeKutta (explicit_rk.cpp) runs any of them.
#pragma once

#include <array>

namespace skymbd::integrate {

inline constexpr int kMaxStages = 7;

struct ButcherTable {
  const char* name;
  int stages;
  int order;           ///< of the propagated solution (weights b)
  int embedded_order;  ///< of the embedded solution (b - e); 0: no error estimate (fixed steps only)
  /// First same as last: the last stage is f at the step's end (c = 1, a row = b).
  bool fsal;
  bool pi_control;     ///< the method's own step control is PI (else I)
  std::array<double, kMaxStages> c;
  std::array<std::array<double, kMaxStages>, kMaxStages> a;  ///< a[i][j], j < i
  std::array<double, kMaxStages> b;
  std::array<double, kMaxStages> e;  ///< b - b_embedded: the local error estimate is h sum e_j k_j
  /// Continuous extension: y(t + theta h) = y + h sum_j w_j(theta) k_j, the weights written into
  /// w (stages of them); nullptr: none. Its order is dense_order.
  void (*dense)(double theta, double* w);
  int dense_order;
};

/// The tables makeIntegrator knows: rkf45, dopri5, tsit5, bs32, rk4 (nullptr for any other name).
const ButcherTable* butcherTable(const char* name);

}  // namespace skymbd::integrate
