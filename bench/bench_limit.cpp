// BM_ChainKernel/chain<N>: the yardstick for the acceleration analysis (issue 15). The same
// computation as BM_Acceleration/proposed/chain<N> (qdd and lambda of chainN at the rig's state:
// sine and cosine of every body, gamma, Q, C = Phi_q M^-1 Phi_q^T, its LDL^T, the two sweeps,
// qdd = M^-1 (Q - Phi_q^T lambda)), written for this one mechanism only: pin joints in model
// order (joint k between body k-1, or the ground, and body k), so that C is block tridiagonal
// with 2x2 blocks and everything is one forward sweep over the links (evaluate, assemble,
// factorise, forward substitution) and one backward sweep (back substitution, qdd), with the 2x2
// algebra written out and no index arrays. No generality at all: it tells how far the general
// engine is from what the arithmetic of this problem needs on this machine.
//
// Set-up checks that its qdd equals skymbd's to 1e-14 N (relative to max |qdd|; round-off grows
// with the length of the chain), so the kernel is also an independent formulation of the chain's
// dynamics; the difference is the counter rel_diff.
#include "fixture.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace skymbd;
using namespace skymbd::bench;

/// The chain's data, laid out for the kernel, and its work arrays (allocated once).
struct ChainKernel {
  int n = 0;
  std::vector<double> sxi, syi, sxj, syj;  // (n) joint k: point on body k-1 (or the ground), on body k
  std::vector<double> mi, ji;              // (n) 1/m, 1/J of body k
  double gx = 0.0, gy = 0.0;
  // per joint k: L_k = C_{k,k-1} D_{k-1}^-1 (4), D_k^-1 (3, symmetric), z_k (2); per body: u, v
  std::vector<double> L, Dinv, z, u, v;

  explicit ChainKernel(const System& sys) {
    const Model& m = sys.model();
    n = sys.numBodies();
    if (static_cast<int>(m.joints.size()) != n || !m.loads.empty() || !m.drivers.empty())
      fail(m.name + ": the chain kernel needs n pin joints and no loads or drivers");
    for (int k = 0; k < n; ++k) {
      const Joint& jt = m.joints[k];
      if (jt.type != JointType::revolute || jt.body_i != (k == 0 ? kGround : k - 1) || jt.body_j != k)
        fail(m.name + ": joint " + std::to_string(k) + " is not a pin between bodies k-1 and k");
      sxi.push_back(jt.point_i.x()), syi.push_back(jt.point_i.y());
      sxj.push_back(jt.point_j.x()), syj.push_back(jt.point_j.y());
      mi.push_back(1.0 / m.bodies[k].mass), ji.push_back(1.0 / m.bodies[k].inertia);
    }
    gx = m.gravity.x(), gy = m.gravity.y();
    L.assign(4 * static_cast<std::size_t>(n), 0.0);
    Dinv.assign(3 * static_cast<std::size_t>(n), 0.0);
    z.assign(2 * static_cast<std::size_t>(n), 0.0);
    u.assign(2 * static_cast<std::size_t>(n), 0.0);
    v.assign(2 * static_cast<std::size_t>(n), 0.0);
  }

  // Phi_k = r_{k-1} + A_{k-1} si_k - r_k - A_k sj_k. With a_k = A_{k-1} si_k, b_k = A_k sj_k, the
  // Jacobian blocks are [I, a_k^perp] on body k-1 and [-I, -b_k^perp] on body k (perp = (-y, x)),
  // gamma_k = a_k w_{k-1}^2 - b_k w_k^2.
  void run(const double* q, const double* qd, double* qdd, double* lambda) {
    // forward: link k's blocks of C, its 2x2 LDL^T step and forward substitution
    double ax = 0.0, ay = 0.0, w_prev = 0.0;  // a_k = A_{k-1} si_k and w_{k-1} (ground: 0)
    double c_prev = 1.0, s_prev = 0.0;        // rotation of body k-1
    double mi_prev = 0.0, ji_prev = 0.0;      // body k-1 (the ground: infinite mass)
    double bpx = 0.0, bpy = 0.0;              // b_{k-1}^perp, on body k-1 from joint k-1
    double xr_prev = 0.0, yr_prev = 0.0, xp_prev = 0.0;  // M^-1 Q of body k-1
    double z0p = 0.0, z1p = 0.0, d00p = 0.0, d01p = 0.0, d11p = 0.0;  // z_{k-1}, D_{k-1}^-1
    for (int k = 0; k < n; ++k) {
      const double phi = q[3 * k + 2], w = qd[3 * k + 2];
      const double c = std::cos(phi), s = std::sin(phi);
      if (k > 0) {
        ax = c_prev * sxi[k] - s_prev * syi[k];
        ay = s_prev * sxi[k] + c_prev * syi[k];
      } else {
        ax = sxi[0], ay = syi[0];
      }
      const double bx = c * sxj[k] - s * syj[k], by = s * sxj[k] + c * syj[k];
      const double apx = -ay, apy = ax;   // a^perp: column phi of the block on body k-1
      const double bqx = -by, bqy = bx;   // b^perp
      u[2 * k] = apx, u[2 * k + 1] = apy;
      v[2 * k] = bqx, v[2 * k + 1] = bqy;
      const double mik = mi[k], jik = ji[k];
      // M^-1 Q: gravity only
      const double xr = gx, yr = gy, xp = 0.0;
      // rhs_k = Phi_q^k x - gamma_k
      const double g0 = ax * w_prev * w_prev - bx * w * w, g1 = ay * w_prev * w_prev - by * w * w;
      const double r0 = (xr_prev + apx * xp_prev) - (xr + bqx * xp) - g0;
      const double r1 = (yr_prev + apy * xp_prev) - (yr + bqy * xp) - g1;
      // C_kk = (mi_{k-1} + mi_k) I + ji_{k-1} a^perp a^perp^T + ji_k b^perp b^perp^T
      double c00 = mi_prev + mik + ji_prev * apx * apx + jik * bqx * bqx;
      double c01 = ji_prev * apx * apy + jik * bqx * bqy;
      double c11 = mi_prev + mik + ji_prev * apy * apy + jik * bqy * bqy;
      double z0 = r0, z1 = r1;
      if (k > 0) {
        // C_{k,k-1} = [I, a_k^perp] M_{k-1}^-1 [-I, -b_{k-1}^perp]^T = -mi_{k-1} I - ji_{k-1} a^perp b_{k-1}^perp^T
        const double e00 = -mi_prev - ji_prev * apx * bpx, e01 = -ji_prev * apx * bpy;
        const double e10 = -ji_prev * apy * bpx, e11 = -mi_prev - ji_prev * apy * bpy;
        // L = E D_{k-1}^-1; C_kk -= L E^T; z_k = r_k - L z_{k-1}
        const double l00 = e00 * d00p + e01 * d01p, l01 = e00 * d01p + e01 * d11p;
        const double l10 = e10 * d00p + e11 * d01p, l11 = e10 * d01p + e11 * d11p;
        c00 -= l00 * e00 + l01 * e01;
        c01 -= l00 * e10 + l01 * e11;
        c11 -= l10 * e10 + l11 * e11;
        z0 -= l00 * z0p + l01 * z1p;
        z1 -= l10 * z0p + l11 * z1p;
        double* Lk = L.data() + 4 * k;
        Lk[0] = l00, Lk[1] = l01, Lk[2] = l10, Lk[3] = l11;
      }
      const double det = c00 * c11 - c01 * c01;
      const double id = 1.0 / det;
      d00p = c11 * id, d01p = -c01 * id, d11p = c00 * id;
      double* Dk = Dinv.data() + 3 * k;
      Dk[0] = d00p, Dk[1] = d01p, Dk[2] = d11p;
      z[2 * k] = z0, z[2 * k + 1] = z1;
      z0p = z0, z1p = z1;
      c_prev = c, s_prev = s, w_prev = w, mi_prev = mik, ji_prev = jik;
      bpx = bqx, bpy = bqy;
      xr_prev = xr, yr_prev = yr, xp_prev = xp;
    }
    // backward: y_k = D_k^-1 z_k - L_{k+1}^T y_{k+1}; qdd_k = x_k - M_k^-1 (J_kk^T y_k + J_{k+1,k}^T y_{k+1})
    double y0n = 0.0, y1n = 0.0;  // y_{k+1}
    for (int k = n - 1; k >= 0; --k) {
      const double* Dk = Dinv.data() + 3 * k;
      double y0 = Dk[0] * z[2 * k] + Dk[1] * z[2 * k + 1];
      double y1 = Dk[1] * z[2 * k] + Dk[2] * z[2 * k + 1];
      double upx = 0.0, upy = 0.0;  // a_{k+1}^perp (none past the last link)
      if (k + 1 < n) {
        const double* Ln = L.data() + 4 * (k + 1);
        y0 -= Ln[0] * y0n + Ln[2] * y1n;
        y1 -= Ln[1] * y0n + Ln[3] * y1n;
        upx = u[2 * (k + 1)], upy = u[2 * (k + 1) + 1];
      }
      lambda[2 * k] = y0, lambda[2 * k + 1] = y1;
      // J_kk^T y_k = [-y_k; -b^perp . y_k], J_{k+1,k}^T y_{k+1} = [y_{k+1}; a_{k+1}^perp . y_{k+1}]
      const double fx = -y0 + y0n, fy = -y1 + y1n;
      const double fp = -(v[2 * k] * y0 + v[2 * k + 1] * y1) + (upx * y0n + upy * y1n);
      qdd[3 * k] = gx - mi[k] * fx;
      qdd[3 * k + 1] = gy - mi[k] * fy;
      qdd[3 * k + 2] = -ji[k] * fp;
      y0n = y0, y1n = y1;
    }
  }
};

void chainKernelBench(benchmark::State& state, const std::string& model) {
  Rig& r = rig(model, "proposed");
  ChainKernel kern(r.sys);
  std::vector<double> qdd(r.q.size()), lambda(static_cast<std::size_t>(r.sys.nc()));
  // skymbd's answer at the same state, and the kernel's against it
  r.sim->analyzer().acceleration(0.0, r.q.data(), r.qd.data(), r.qdd.data(), r.lambda.data());
  kern.run(r.q.data(), r.qd.data(), qdd.data(), lambda.data());
  double scale = 0.0, err = 0.0;
  for (std::size_t i = 0; i < qdd.size(); ++i) {
    scale = std::max(scale, std::abs(r.qdd[i]));
    err = std::max(err, std::abs(qdd[i] - r.qdd[i]));
  }
  if (!(err <= 1e-14 * static_cast<double>(qdd.size() / 3) * scale)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, ": the chain kernel's qdd differs from skymbd's by %.3g (relative)", err / scale);
    fail(model + buf);
  }
  for (auto _ : state) {
    kern.run(r.q.data(), r.qd.data(), qdd.data(), lambda.data());
    benchmark::DoNotOptimize(qdd.data());
    benchmark::ClobberMemory();
  }
  const int links = r.sys.numBodies();
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * links);
  state.counters["links"] = links;
  state.counters["per_link"] =
      benchmark::Counter(links, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["rel_diff"] = err / scale;
}

const bool registered = [] {
  for (int n : {7, 64, 1024, 10000}) {
    const std::string m = "chain" + std::to_string(n);
    benchmark::RegisterBenchmark(("BM_ChainKernel/" + m).c_str(), chainKernelBench, m)->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
