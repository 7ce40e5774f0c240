// The model: planar rigid bodies, joints between them (or the ground), applied loads.
// Plain data, validated once by validate(); everything downstream reads it as const.
#pragma once

#include "elements/expression.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace skymbd {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
/// A unit quaternion (Euler parameters) scalar first: (w, x, y, z) = (e0, e1, e2, e3).
using Quat = Eigen::Vector4d;

/// A model file's name, one string shared by every mark made in that file (a string in each
/// element's mark was an allocation per element: 80 MB at a million links).
class FileName {
 public:
  FileName() = default;
  FileName(std::string s) : p_(s.empty() ? nullptr : std::make_shared<const std::string>(std::move(s))) {}
  FileName(const char* s) : FileName(std::string(s)) {}
  const std::string& str() const { return p_ ? *p_ : empty_(); }
  operator const std::string&() const { return str(); }
  bool empty() const { return !p_ || p_->empty(); }
  friend bool operator==(const FileName& a, const std::string& b) { return a.str() == b; }
  friend std::ostream& operator<<(std::ostream& os, const FileName& f) { return os << f.str(); }

 private:
  static const std::string& empty_() {
    static const std::string e;
    return e;
  }
  std::shared_ptr<const std::string> p_;
};

/// Where an element was written: file and 1-based line/column (0 when not from a file).
struct SourceMark {
  FileName file;
  int line = 0;
  int column = 0;
};

/// An error in a model, with the place it refers to; what() is one line "file:line:col: msg".
class ModelError : public std::runtime_error {
 public:
  ModelError(const SourceMark& mark, const std::string& message);
  const SourceMark& mark() const { return mark_; }
  const std::string& detail() const { return detail_; }

 private:
  SourceMark mark_;
  std::string detail_;
};

/// Index of the ground in body references.
inline constexpr int kGround = -1;

/// A planar rigid body; its frame sits at the centre of mass.
struct Body {
  std::string name;
  double mass = 0.0;     ///< m [kg]
  double inertia = 0.0;  ///< centroidal moment of inertia J [kg m^2]
  Vec2 position = Vec2::Zero();  ///< initial centre of mass r [m]
  double angle = 0.0;            ///< initial angle phi [rad]
  Vec2 velocity = Vec2::Zero();  ///< initial velocity of the centre of mass [m/s]
  double angular_velocity = 0.0; ///< initial phi' [rad/s]
  SourceMark mark;
};

/// The joint types; each is one file under src/elements/joints/ and one entry of the type list in
/// src/elements/registry.hpp (same order: checked at compile time). Rows and fields: docs/model-format.md.
enum class JointType {
  revolute,                ///< point P_i of body i coincides with point P_j of body j (2 equations)
  translational,           ///< P_j on the line through P_i along axis_i, no relative rotation (2)
  fixed,                   ///< weld: points coincide and relative angle constant (3)
  distance,                ///< massless rod: |r_Pj - r_Pi| = distance (1)
  revolute_translational,  ///< P_j at a constant distance from the line through P_i along axis_i (1)
  point_on_line,           ///< P_j on the line through P_i along axis_i: a pin in a slot (1)
  gear,                    ///< phi_j - phi_c = ratio (phi_i - phi_c) + angle, c the carrier (1)
  rack_pinion,             ///< rack body_i (pitch line P_i, axis_i), pinion body_j (centre P_j, radius) (1)
};


struct Joint {
  std::string name;
  JointType type = JointType::revolute;
  int body_i = kGround;            ///< index into Model::bodies or kGround
  int body_j = kGround;
  int carrier = kGround;           ///< gear: the body both gears turn on (or the ground)
  Vec2 point_i = Vec2::Zero();     ///< s_P_i, in body i's frame (global for the ground)
  Vec2 point_j = Vec2::Zero();     ///< s_P_j, in body j's frame
  Vec2 axis_i = Vec2::UnitX();     ///< line/sliding axis in body i's frame (unit)
  /// translational/fixed: phi_j - phi_i held; gear: offset. Unset: the value at the model's
  /// initial state, filled in by elements::complete (a model file read, or a System made)
  std::optional<double> angle;
  double distance = 0.0;           ///< distance: rod length; revolute_translational: offset from the line
  double ratio = 1.0;              ///< gear: (phi_j - phi_c)' / (phi_i - phi_c)'
  double radius = 0.0;             ///< rack_pinion: pitch radius of the pinion (signed, see the element)
  SourceMark mark;
};

/// Prescribed motion as a constraint: a coordinate of a body, or the relative coordinate of a
/// revolute (angle phi_j - phi_i) or translational joint (slide of P_j along the axis), = f(t).
enum class DriverType { coordinate, joint };

struct Driver {
  std::string name;
  DriverType type = DriverType::coordinate;
  int body = 0;                    ///< coordinate: the body
  int coordinate = 0;              ///< coordinate: 0 x, 1 y, 2 phi
  int joint = 0;                   ///< joint: index into Model::joints (revolute or translational)
  TimeFunction position;           ///< f(t)
  SourceMark mark;
};

/// The force element types; each is one file under src/elements/forces/ and one entry of the
/// force type list in src/elements/registry.hpp. Gravity is the model's, on every body.
enum class LoadType {
  force,                     ///< a force at a body point, components f(t), global or body axes
  torque,                    ///< a torque on a body, f(t)
  spring_damper,             ///< translational spring-damper-actuator between two points
  rotational_spring_damper,  ///< rotational spring-damper-actuator between two bodies
};

struct Load {
  std::string name;
  LoadType type = LoadType::force;
  int body = 0;                ///< body (force, torque) or body_i (two-body elements); kGround allowed for body_i there
  int body_j = kGround;        ///< two-body elements: the second body (or the ground)
  Vec2 point = Vec2::Zero();   ///< force: point of application; spring_damper: point_i (body frames)
  Vec2 point_j = Vec2::Zero(); ///< spring_damper: point on body_j
  TimeFunction force_x, force_y;  ///< force: components, global axes unless body_frame
  bool body_frame = false;     ///< force: components in the body's frame (they turn with it)
  TimeFunction torque;         ///< torque: counter-clockwise positive [N m]
  double stiffness = 0.0;      ///< spring_damper [N/m], rotational [N m/rad]
  double damping = 0.0;        ///< [N s/m], [N m s/rad]
  /// spring_damper [m]; unset: the length at the model's initial state (elements::complete)
  std::optional<double> free_length;
  /// rotational_spring_damper [rad]; unset: the relative angle at the initial state
  std::optional<double> free_angle;
  TimeFunction actuator;       ///< added to the tension (moment) [N], [N m]
  SourceMark mark;
  /// force: the components as a vector at t
  Vec2 forceAt(double t) const { return Vec2(force_x.value(t), force_y.value(t)); }
};

/// A named group of bodies for the partitioned solver (section 4 of the method).
struct Subsystem {
  std::string name;
  std::vector<int> bodies;  ///< indices into Model::bodies
  SourceMark mark;
};

/// Solver and integration settings; a model file may set them, the command line overrides.
struct Settings {
  /// A run reports at every multiple of report_step up to t_end: this many at most.
  static constexpr double kMaxReports = 1e7;
  /// Tolerances below 100 epsilon cannot be reached in double precision.
  static constexpr double kMinTol = 100 * 2.220446049250313e-16;
  double t_end = 5.0;
  double report_step = 0.05;
  double tol = 1e-4;       ///< error tolerance (relative and absolute) of the paper's norm
  double nr_tol = 1e-3;    ///< Newton–Raphson tolerance of the position analysis
  int nr_max_iter = 25;
  std::string solver = "proposed";
  std::string ordering = "sloan";
  long max_steps = 10000000;
  std::string integrator = "rkf45";  ///< kIntegratorNames (integrate/integrator.hpp)
  std::string error_norm = "paper";  ///< paper (tol, per unit step, max norm) or rms (rtol, atol)
  double rtol = 0.0;                 ///< rms norm: relative tolerance (0: tol)
  double atol = 0.0;                 ///< rms norm: absolute tolerance (0: rtol)
  double fixed_step = 0.0;           ///< > 0: every step this long, no error control (real time)
  /// After each step the position analysis corrects q: always (the paper's local
  /// parametrization, |Phi| to rounding) or only where |Phi| exceeds nr_tol ("violated", as
  /// Simbody projects by default); the velocities are projected after every step either way.
  std::string projection = "always";
};

/// The values of Settings::projection, the default first.
inline constexpr const char* kProjectionNames[] = {"always", "violated"};

// ---- spatial models (issue 14; `dimension: 3` in a model file) -------------------------------
// Coordinates and conventions: src/elements/spatial/frame.hpp. Axes are right-handed; y is up by
// default (gravity (0, -9.81, 0)), so that a planar model is the spatial one in the xy plane.

/// A spatial rigid body; its frame sits at the centre of mass.
struct Body3 {
  std::string name;
  double mass = 0.0;                     ///< m [kg]
  Mat3 inertia = Mat3::Zero();           ///< about the centre of mass in body axes [kg m^2]: symmetric, positive definite
  Vec3 position = Vec3::Zero();          ///< initial centre of mass r [m]
  Quat orientation = Quat(1, 0, 0, 0);   ///< initial orientation, body axes to global (unit)
  Vec3 velocity = Vec3::Zero();          ///< initial r' [m/s]
  Vec3 angular_velocity = Vec3::Zero();  ///< initial angular velocity in GLOBAL axes [rad/s]
  SourceMark mark;
};

/// The spatial joint types (src/elements/spatial/joints.hpp states each one's rows).
enum class JointType3 {
  spherical,      ///< P_i = P_j (3 rows)
  revolute,       ///< P_i = P_j, axis_j parallel to axis_i (5)
  universal,      ///< P_i = P_j, axis_j normal to axis_i: the two axes of the cross (4)
  cylindrical,    ///< P_j on the line through P_i along axis_i, axis_j parallel to it (4)
  translational,  ///< cylindrical and no rotation about the axis (5)
  fixed,          ///< weld (6)
  distance,       ///< |P_j - P_i| = distance (1)
};

/// A spatial joint's geometry, in body axes (global axes for the ground).
struct JointGeometry3 {
  Vec3 point_i = Vec3::Zero();  ///< s'_i: P_i in body i
  Vec3 point_j = Vec3::Zero();  ///< s'_j: P_j in body j
  Vec3 axis_i = Vec3::UnitZ();  ///< h'_i: the joint axis in body i (unit)
  Vec3 axis_j = Vec3::UnitZ();  ///< h'_j: the joint axis in body j (universal: the cross's other axis)
  Vec3 ref_i = Vec3::UnitX();   ///< f'_i: unit, normal to axis_i (the zero of the joint angle)
  Vec3 ref_j = Vec3::UnitX();   ///< f'_j: unit, normal to axis_j
  double distance = 1.0;        ///< distance: L > 0
};

struct Joint3 {
  std::string name;
  JointType3 type = JointType3::spherical;
  int body_i = kGround;  ///< index into SpatialModel::bodies or kGround
  int body_j = kGround;
  JointGeometry3 geometry;
  SourceMark mark;
};

/// Prescribed motion of a revolute joint (the angle of body j about the axis, from ref_i to
/// ref_j) or of a translational joint (the slide of P_j along the axis) as f(t).
struct Driver3 {
  std::string name;
  int joint = 0;          ///< index into SpatialModel::joints: revolute or translational
  TimeFunction position;  ///< f(t) [rad] or [m]
  SourceMark mark;
};

enum class LoadType3 {
  force,                     ///< a force at a body point, components f(t), global or body axes
  torque,                    ///< a torque on a body, components f(t), global or body axes
  spring_damper,             ///< translational spring-damper-actuator between two points
  rotational_spring_damper,  ///< about a revolute joint's axis, on its relative angle
};

struct Load3 {
  std::string name;
  LoadType3 type = LoadType3::force;
  int body = 0;                 ///< force, torque: the body; two-body elements: body_i (kGround allowed)
  int body_j = kGround;         ///< spring_damper: the second body
  int joint = -1;               ///< rotational_spring_damper: the revolute joint (its bodies, axis and angle)
  Vec3 point = Vec3::Zero();    ///< force: point of application; spring_damper: point_i (body axes)
  Vec3 point_j = Vec3::Zero();  ///< spring_damper: the point on body_j
  TimeFunction force[3];        ///< force: components, global axes unless body_frame
  TimeFunction torque[3];       ///< torque: components, global axes unless body_frame
  bool body_frame = false;      ///< components in the body's axes (they turn with it)
  double stiffness = 0.0;       ///< [N/m], [N m/rad]
  double damping = 0.0;         ///< [N s/m], [N m s/rad]
  std::optional<double> free_length;  ///< spring_damper [m]; unset: the length at the initial state
  std::optional<double> free_angle;   ///< rotational [rad]; unset: the angle at the initial state
  TimeFunction actuator;        ///< added to the tension (moment) [N], [N m]
  SourceMark mark;
};

/// The bodies and elements of a spatial model (Model::dimension == 3).
struct SpatialModel {
  Vec3 gravity = Vec3(0.0, -9.81, 0.0);
  std::vector<Body3> bodies;
  std::vector<Joint3> joints;
  std::vector<Driver3> drivers;
  std::vector<Load3> loads;
};

struct Model {
  std::string name;
  SourceMark mark;             ///< the file as a whole
  /// 2: planar (bodies, joints, loads, drivers below); 3: spatial (`spatial`; the planar
  /// vectors stay empty). A model file's top-level `dimension:` (default 2).
  int dimension = 2;
  SpatialModel spatial;
  Vec2 gravity = Vec2(0.0, -9.81);
  std::vector<Body> bodies;
  std::vector<Joint> joints;
  std::vector<Load> loads;
  std::vector<Driver> drivers;
  std::vector<Subsystem> subsystems;  ///< empty, or every body in exactly one
  Settings settings;

  /// Bodies (ground excluded), planar or spatial.
  int numBodies() const { return static_cast<int>(dimension == 3 ? spatial.bodies.size() : bodies.size()); }
  /// Index of the body called name, kGround for "ground", -2 when there is none.
  int findBody(const std::string& name) const;
  /// Name of a body index ("ground" for kGround).
  std::string bodyName(int index) const;
  /// Joints, then drivers: the constraint elements, in the order of their rows (planar or
  /// spatial, as constraintName and constraintBodies).
  int numConstraintElements() const {
    return static_cast<int>(dimension == 3 ? spatial.joints.size() + spatial.drivers.size()
                                           : joints.size() + drivers.size());
  }
  /// Name of constraint element c (a joint, or a driver past the joints).
  const std::string& constraintName(int c) const;
  /// The bodies constraint element c acts on (ground included, as kGround): n of them, at most 3
  /// (a spatial element: 2, a driver those of its joint).
  int constraintBodies(int c, int bodies[3]) const;
  /// Checks every value (element-specific checks: elements::validate); throws ModelError
  /// naming the element and its place.
  void validate() const;
};

}  // namespace skymbd
