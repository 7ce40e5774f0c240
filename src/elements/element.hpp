// The element contract. A constraint element (a joint type or a driver type) and a force element
// (a load type) is one struct in one file under src/elements/{joints,drivers,forces}/, with
// static members only, and one entry in a type list of src/elements/registry.hpp:
//
//   constraint:  kName, kAliases, kRows, kFields; read, write, validate (model file and checks);
//                evaluate(element, ConstraintView): Phi, its Jacobian blocks per body, Phi_t and
//                gamma = -(Phi_q qd)_q qd - 2 Phi_qt qd - Phi_tt (so that Phi_q qdd = gamma).
//   force:       kName, kFields, kBodies; read, write, validate;
//                evaluate(load, ForceView): Q on its one or two bodies from (t, q, qd), and on
//                request dQ/dq and dQ/dqd; potential(load, frames, t) (0 when none);
//                power(load, frames, t, dissipated, input): the dissipated and the supplied power.
//
// Elements see their bodies as Frames (planar.hpp) and write into the views below, never into
// the System: src/elements stands below src/assembly and never includes it.
#pragma once

#include "elements/planar.hpp"

#include <string>
#include <string_view>

namespace skymbd::elements {

/// What an evaluation asks for (System::What uses the same bits).
enum Want : unsigned {
  kWantPhi = 1,
  kWantJacobian = 2,
  kWantPhiT = 4,
  kWantGamma = 8,
  kWantForces = 16,
  kWantForceJacobians = 32,
};

/// Up to this many bodies per constraint element (a gear on a moving carrier: 3).
inline constexpr int kMaxElementBodies = 3;
/// Up to this many rows per constraint element.
inline constexpr int kMaxElementRows = 3;

/// A constraint element's model data: a joint, or a driver with the joint it drives (if any).
struct ConstraintElement {
  const Joint* joint = nullptr;
  const Driver* driver = nullptr;
};

/// Where a constraint element writes at one state: its rows of Phi, Phi_t, gamma (first row),
/// and a rows x 3 row-major Jacobian block per body (J[k] nullptr: body k is the ground, or the
/// Jacobian is not wanted). f[k] is the frame of body k in the order Model::constraintBodies gives.
struct ConstraintView {
  unsigned what = 0;
  double t = 0.0;
  const Frame* f[kMaxElementBodies] = {nullptr, nullptr, nullptr};
  double* Phi = nullptr;
  double* Phi_t = nullptr;
  double* gamma = nullptr;
  double* J[kMaxElementBodies] = {nullptr, nullptr, nullptr};
};

/// Where a force element writes: Q per body (3 values, written, not added; nullptr for the
/// ground), and when wanted the 6 x 6 row-major dQ/dq and dQ/dqd over (body i, body j) with
/// rows Q_i then Q_j and columns q_i then q_j (rows and columns of the ground are written too,
/// as if it moved; the System ignores them).
struct ForceView {
  unsigned what = 0;
  double t = 0.0;
  const Frame* f[2] = {nullptr, nullptr};
  double* Q[2] = {nullptr, nullptr};
  double* K = nullptr;  ///< dQ/dq (36)
  double* D = nullptr;  ///< dQ/dqd (36)
};

/// Fields of one element in a model file, for an element's read(): each call names a field,
/// whether it must be there and its default, and fails with the place of that field.
class FieldSource {
 public:
  virtual ~FieldSource() = default;
  virtual const Model& model() const = 0;
  virtual bool has(const char* key) const = 0;
  virtual double number(const char* key, bool required, double fallback) const = 0;
  virtual Vec2 vec2(const char* key, bool required, const Vec2& fallback) const = 0;
  /// A body by name (kGround for "ground").
  virtual int body(const char* key, bool required, int fallback) const = 0;
  /// A joint (already read) by name: its index.
  virtual int joint(const char* key) const = 0;
  /// A number or an expression of t.
  virtual TimeFunction function(const char* key, bool required, double fallback) const = 0;
  /// A vector of two numbers or expressions of t.
  virtual void functions2(const char* key, bool required, TimeFunction& x, TimeFunction& y) const = 0;
  /// One of the given words (a null-terminated list): its index.
  virtual int choice(const char* key, bool required, int fallback, const char* const* words) const = 0;
  /// A unit direction (normalised from any nonzero vector).
  Vec2 axis(const char* key, bool required, const Vec2& fallback) const;
  [[noreturn]] virtual void fail(const char* key, const std::string& message) const = 0;
};

/// Where an element's write() puts its fields (the model file writer).
class FieldSink {
 public:
  virtual ~FieldSink() = default;
  virtual void number(const char* key, double v) = 0;
  virtual void vec2(const char* key, const Vec2& v) = 0;
  virtual void body(const char* key, int b) = 0;
  virtual void joint(const char* key, int j) = 0;
  virtual void function(const char* key, const TimeFunction& f) = 0;
  virtual void functions2(const char* key, const TimeFunction& x, const TimeFunction& y) = 0;
  virtual void word(const char* key, const char* w) = 0;
};

/// The angle of a body at the model's initial state (0 for the ground).
inline double initialAngle(const Model& m, int body) { return body == kGround ? 0.0 : m.bodies[body].angle; }
/// A body point in global axes at the model's initial state.
Vec2 initialPoint(const Model& m, int body, const Vec2& s);

/// "joint 'name'" etc. for messages.
std::string describe(const char* kind, const std::string& name);

}  // namespace skymbd::elements
