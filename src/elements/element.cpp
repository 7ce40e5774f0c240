#include "elements/element.hpp"

#include <cmath>

namespace skymbd::elements {

Vec2 FieldSource::axis(const char* key, bool required, const Vec2& fallback) const {
  Vec2 a = vec2(key, required, fallback);
  const double scale = a.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) fail(key, "the axis must be a nonzero vector, got [0, 0]");
  // normalised; a unit axis (as written by writeModelYaml) is kept bit for bit
  if (!(std::abs(a.norm() - 1.0) <= 1e-15)) a = (a / scale).normalized();  // no overflow in the norm
  return a;
}

Vec2 initialPoint(const Model& m, int body, const Vec2& s) {
  if (body == kGround) return s;
  const Body& b = m.bodies[body];
  const double c = std::cos(b.angle), sn = std::sin(b.angle);
  return b.position + Vec2(c * s.x() - sn * s.y(), sn * s.x() + c * s.y());
}

std::string describe(const char* kind, const std::string& name) { return std::string(kind) + " '" + name + "'"; }

}  // namespace skymbd::elements
