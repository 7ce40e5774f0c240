// The type lists: every element type, in the order of its enum in model.hpp (registry.cpp checks
// the order at compile time). A new element type is one file under joints/, drivers/ or forces/
// and one entry here. registry.hpp gives the rest of the code what it needs of the types by
// table; this header is for the few places that dispatch on the type in a hot loop (System).
#pragma once

#include "elements/drivers/coordinate.hpp"
#include "elements/drivers/joint.hpp"
#include "elements/forces/point_force.hpp"
#include "elements/forces/rotational_spring_damper.hpp"
#include "elements/forces/spring_damper.hpp"
#include "elements/forces/torque.hpp"
#include "elements/joints/distance.hpp"
#include "elements/joints/fixed.hpp"
#include "elements/joints/gear.hpp"
#include "elements/joints/point_on_line.hpp"
#include "elements/joints/rack_pinion.hpp"
#include "elements/joints/revolute.hpp"
#include "elements/joints/translational.hpp"

#include <tuple>
#include <utility>

namespace skymbd::elements {

using JointTypes = std::tuple<Revolute, Translational, Fixed, Distance, RevoluteTranslational, PointOnLine, Gear, RackPinion>;
using DriverTypes = std::tuple<CoordinateDriver, JointDriver>;
using ForceTypes = std::tuple<PointForce, Torque, SpringDamper, RotationalSpringDamper>;

/// f((Type*) nullptr) for the entry of the list at index (nothing when out of range).
template <class List, class F>
inline void withType(std::size_t index, F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (void)((index == I ? (f(static_cast<std::tuple_element_t<I, List>*>(nullptr)), true) : false) || ...);
  }(std::make_index_sequence<std::tuple_size_v<List>>{});
}

/// Constraint kinds: the joint types, then the driver types.
inline constexpr int kNumJointKinds = static_cast<int>(std::tuple_size_v<JointTypes>);
inline int constraintKind(const ConstraintElement& e) {
  return e.driver ? kNumJointKinds + static_cast<int>(e.driver->type) : static_cast<int>(e.joint->type);
}

/// f(eval), eval(element, view) being the evaluate of the constraint type of the given kind: one
/// dispatch for a run of elements of one kind, the type's evaluate inlined into f's loop.
template <class F>
inline void withConstraintKind(int kind, F&& f) {
  if (kind < kNumJointKinds) {
    withType<JointTypes>(static_cast<std::size_t>(kind), [&](auto* t) {
      using T = std::remove_pointer_t<decltype(t)>;
      f([](const ConstraintElement& e, const ConstraintView& v) { T::evaluate(*e.joint, v); });
    });
  } else {
    withType<DriverTypes>(static_cast<std::size_t>(kind - kNumJointKinds), [&](auto* t) {
      using T = std::remove_pointer_t<decltype(t)>;
      f([](const ConstraintElement& e, const ConstraintView& v) { T::evaluate(e, v); });
    });
  }
}

/// Evaluates a force element on bodies b[0], b[1] at (q, qd), the type's evaluate inlined; v's
/// frames are filled here, their sine and cosine from rot (setFrame).
inline void evaluateForce(const Load& l, const int b[2], const double* q, const double* qd, const double* rot, Frame f[2],
                          ForceView& v) {
  withType<ForceTypes>(static_cast<std::size_t>(l.type), [&](auto* t) {
    using T = std::remove_pointer_t<decltype(t)>;
    for (int k = 0; k < 2; ++k) {
      setFrame(f[k], b[k], q, qd, rot);
      v.f[k] = &f[k];
    }
    T::evaluate(l, v);
  });
}

}  // namespace skymbd::elements
