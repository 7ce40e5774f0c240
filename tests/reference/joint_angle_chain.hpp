// Independent reference model for tests: planar serial N-link pendulum chain
// in minimal (absolute link angle) coordinates, derived from the Lagrangian.
// Shares no code with the library; depends only on the standard library and Eigen.
//
// Model: links i = 0..N-1 are uniform slender rods (length L, mass m,
// centroidal inertia J = m L^2 / 12). Link 0's (-L/2,0) end is pinned to the
// ground at the origin; link i's (+L/2,0) end is pinned to link i+1's (-L/2,0)
// end. Gravity is (0, -g). phi_i is the absolute angle of link i from the
// global x axis (CCW positive).
//
// With e_k = (cos phi_k, sin phi_k) and the lever factor
//     c_kj = L (k < j),  L/2 (k == j),  0 (k > j),
// the centre of link j is
//     r_j = sum_k c_kj e_k                                          (Eq. 1)
// so v_j = sum_k c_kj w_k e'_k with e'_k = (-sin phi_k, cos phi_k)  (Eq. 2)
//
// Kinetic energy T = 1/2 w^T M(phi) w with
//     M_ik = J delta_ik + m S_ik cos(phi_i - phi_k),
//     S_ik = sum_{j >= max(i,k)} c_ij c_kj                          (Eq. 3)
// Potential energy V = m g sum_j y_j = m g sum_k sin(phi_k) sum_j c_kj.
//
// Lagrange's equations d/dt(dT/dw_i) - dT/dphi_i + dV/dphi_i = 0 give
//     M alpha = f,
//     f_i = -m sum_k S_ik sin(phi_i - phi_k) w_k^2
//           - m g cos(phi_i) sum_j c_ij                             (Eq. 4)
// (the w_i w_k cross terms of d/dt(M) w and dT/dphi cancel exactly).
//
// COM accelerations (time derivative of Eq. 2):
//     a_j = sum_k c_kj (alpha_k e'_k - w_k^2 e_k)                   (Eq. 5)
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

namespace skymbd::testref {

struct ChainState {
    std::vector<double> x, y, phi, vx, vy, w;  // COM positions/velocities, angles/rates
};

struct ChainAccel {
    std::vector<double> ax, ay, alpha;  // COM accelerations, angular accelerations
};

namespace detail {
// Lever factor c_kj of link k's angle on the centre of link j.
inline double lever(int k, int j, double L) {
    return k < j ? L : (k == j ? 0.5 * L : 0.0);
}
}  // namespace detail

// Eqs. 1 and 2: COM positions and velocities from absolute angles and rates.
inline ChainState chainStateFromAngles(int N, double L, const std::vector<double>& phi,
                                       const std::vector<double>& w) {
    const auto n = static_cast<std::size_t>(N);
    ChainState s{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0), phi,
                 std::vector<double>(n, 0.0), std::vector<double>(n, 0.0), w};
    for (int j = 0; j < N; ++j) {
        for (int k = 0; k <= j; ++k) {
            const auto uk = static_cast<std::size_t>(k), uj = static_cast<std::size_t>(j);
            const double c = detail::lever(k, j, L);
            s.x[uj] += c * std::cos(phi[uk]);
            s.y[uj] += c * std::sin(phi[uk]);
            s.vx[uj] -= c * w[uk] * std::sin(phi[uk]);
            s.vy[uj] += c * w[uk] * std::cos(phi[uk]);
        }
    }
    return s;
}

// Eqs. 3-5: solve M(phi) alpha = f(phi, w), then map to COM accelerations.
inline ChainAccel jointAngleChainAccelerations(int N, double L, double m, double g,
                                               const std::vector<double>& phi,
                                               const std::vector<double>& w) {
    const double J = m * L * L / 12.0;
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(N, N);  // S_ik of Eq. 3
    for (int i = 0; i < N; ++i)
        for (int k = 0; k < N; ++k)
            for (int j = std::max(i, k); j < N; ++j)
                S(i, k) += detail::lever(i, j, L) * detail::lever(k, j, L);

    Eigen::MatrixXd M(N, N);
    Eigen::VectorXd f(N);
    for (int i = 0; i < N; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        double leverSum = 0.0;  // sum_j c_ij
        for (int j = i; j < N; ++j) leverSum += detail::lever(i, j, L);
        f(i) = -m * g * std::cos(phi[ui]) * leverSum;  // gravity part of Eq. 4
        for (int k = 0; k < N; ++k) {
            const auto uk = static_cast<std::size_t>(k);
            const double d = phi[ui] - phi[uk];
            M(i, k) = (i == k ? J : 0.0) + m * S(i, k) * std::cos(d);  // Eq. 3
            f(i) -= m * S(i, k) * std::sin(d) * w[uk] * w[uk];         // velocity part of Eq. 4
        }
    }
    const Eigen::VectorXd alpha = M.ldlt().solve(f);  // M is symmetric positive definite

    const auto n = static_cast<std::size_t>(N);
    ChainAccel a{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0),
                 std::vector<double>(n, 0.0)};
    for (int j = 0; j < N; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        a.alpha[uj] = alpha(j);
        for (int k = 0; k <= j; ++k) {  // Eq. 5
            const auto uk = static_cast<std::size_t>(k);
            const double c = detail::lever(k, j, L), cs = std::cos(phi[uk]), sn = std::sin(phi[uk]);
            const double w2 = w[uk] * w[uk];
            a.ax[uj] += c * (-sn * alpha(k) - cs * w2);
            a.ay[uj] += c * (cs * alpha(k) - sn * w2);
        }
    }
    return a;
}

// Total energy from the Cartesian state: sum_i [ m/2 |v_i|^2 + J/2 w_i^2 + m g y_i ].
inline double chainEnergy(int N, double L, double m, double g, const std::vector<double>& phi,
                          const std::vector<double>& w) {
    const double J = m * L * L / 12.0;
    const ChainState s = chainStateFromAngles(N, L, phi, w);
    double E = 0.0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i)
        E += 0.5 * m * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + 0.5 * J * s.w[i] * s.w[i] +
             m * g * s.y[i];
    return E;
}

// Small-amplitude period of a compound pendulum (mass m, centroidal inertia Jc)
// pivoted at distance d from its centre: T = 2 pi sqrt((Jc + m d^2) / (m g d)).
inline double pendulumSmallAmplitudePeriod(double m, double Jc, double d, double g) {
    return 2.0 * std::numbers::pi * std::sqrt((Jc + m * d * d) / (m * g * d));
}

}  // namespace skymbd::testref
