// What every planar element shares: a body's coordinates (x, y, phi), its frame at a state
// (rotation A(phi), B = dA/dphi), and the row-major layout of a Jacobian block. The per-body
// width and the body-frame kinematics live here and nowhere else in the element layer.
#pragma once

#include "model/model.hpp"

#include <cmath>

namespace skymbd::elements {

/// Coordinates per body: x, y, phi.
inline constexpr int kBodyCoords = 3;

/// Planar kinematics of one body at a state (the ground: r = 0, phi = 0, at rest).
struct Frame {
  Vec2 r = Vec2::Zero();
  Vec2 rd = Vec2::Zero();
  double phi = 0.0, c = 1.0, s = 0.0, w = 0.0;
  struct Uninitialized {};
  Frame() = default;
  /// Storage to be filled by frameOf (hot loops: no stores that are overwritten at once).
  explicit Frame(Uninitialized) : r(), rd() {}
  /// A(phi) v: a body vector in global axes.
  Vec2 A(const Vec2& v) const { return {c * v.x() - s * v.y(), s * v.x() + c * v.y()}; }
  /// dA/dphi v = A(phi + pi/2) v = (A v) turned by +90 degrees: the same products as A v, so an
  /// element that asks for both pays for one (and the values are bit for bit those of the
  /// expanded form, negation being exact).
  Vec2 B(const Vec2& v) const {
    const Vec2 a = A(v);
    return {-a.y(), a.x()};
  }
  /// Velocity of the body point s (body frame): r' + B s phi'.
  Vec2 pointVelocity(const Vec2& sv) const { return rd + B(sv) * w; }
};

/// Fills f with the frame of a body (not the ground) from its coordinates qb, its velocities vb
/// (nullptr: at rest) and the cosine c and sine s of its angle.
inline void setBodyFrame(Frame& f, const double* qb, const double* vb, double c, double s) {
  f.r = Vec2(qb[0], qb[1]);
  f.phi = qb[2];
  f.c = c;
  f.s = s;
  if (vb) {
    f.rd = Vec2(vb[0], vb[1]);
    f.w = vb[2];
  } else {
    f.rd = Vec2::Zero();
    f.w = 0.0;
  }
}

/// Fills f with the frame of body (or the ground) at (q, qd); qd may be nullptr (at rest). rot
/// holds the cosine and sine of every body's angle (System computes them once per evaluation,
/// so that a body shared by several elements costs one sincos, not one each).
inline void setFrame(Frame& f, int body, const double* q, const double* qd, const double* rot) {
  if (body == kGround) {
    f = Frame();
    return;
  }
  setBodyFrame(f, q + kBodyCoords * body, qd ? qd + kBodyCoords * body : nullptr, rot[2 * body], rot[2 * body + 1]);
}

/// The frame of body (or the ground) at (q, qd), its sine and cosine computed here.
inline Frame frameOf(int body, const double* q, const double* qd) {
  if (body == kGround) return Frame();
  Frame f{Frame::Uninitialized{}};
  const double phi = q[kBodyCoords * body + 2];
  setBodyFrame(f, q + kBodyCoords * body, qd ? qd + kBodyCoords * body : nullptr, std::cos(phi), std::sin(phi));
  return f;
}

/// One row of a constraint's Jacobian block with respect to one body (nullptr: the ground).
inline void setRow(double* blk, int row, double dx, double dy, double dphi) {
  if (!blk) return;
  blk[kBodyCoords * row + 0] = dx;
  blk[kBodyCoords * row + 1] = dy;
  blk[kBodyCoords * row + 2] = dphi;
}

}  // namespace skymbd::elements
