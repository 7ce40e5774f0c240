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

/// Fills f with the frame of body (or the ground) at (q, qd); qd may be nullptr (at rest).
/// Rotation = false leaves out the sine and cosine (c = 1, s = 0): for elements that read phi
/// and w only.
template <bool Rotation = true>
inline void setFrame(Frame& f, int body, const double* q, const double* qd) {
  if (body == kGround) {
    f = Frame();
    return;
  }
  const double* qb = q + kBodyCoords * body;
  f.r = Vec2(qb[0], qb[1]);
  f.phi = qb[2];
  f.c = Rotation ? std::cos(qb[2]) : 1.0;
  f.s = Rotation ? std::sin(qb[2]) : 0.0;
  if (qd) {
    const double* vb = qd + kBodyCoords * body;
    f.rd = Vec2(vb[0], vb[1]);
    f.w = vb[2];
  } else {
    f.rd = Vec2::Zero();
    f.w = 0.0;
  }
}

/// setFrame with the sine and cosine read from rot (cos, sin of every body's angle, computed
/// once per evaluation: a body shared by several elements costs one sincos, not one each).
inline void setFrame(Frame& f, int body, const double* q, const double* qd, const double* rot) {
  if (body == kGround) {
    f = Frame();
    return;
  }
  const double* qb = q + kBodyCoords * body;
  f.r = Vec2(qb[0], qb[1]);
  f.phi = qb[2];
  f.c = rot[2 * body];
  f.s = rot[2 * body + 1];
  if (qd) {
    const double* vb = qd + kBodyCoords * body;
    f.rd = Vec2(vb[0], vb[1]);
    f.w = vb[2];
  } else {
    f.rd = Vec2::Zero();
    f.w = 0.0;
  }
}

inline Frame frameOf(int body, const double* q, const double* qd) {
  Frame f{Frame::Uninitialized{}};
  setFrame(f, body, q, qd);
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
