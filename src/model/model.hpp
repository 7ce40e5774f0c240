// The model: planar rigid bodies, joints between them (or the ground), applied loads.
// Plain data, validated once by validate(); everything downstream reads it as const.
#pragma once

#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <vector>

namespace skymbd {

using Vec2 = Eigen::Vector2d;

/// Where an element was written: file and 1-based line/column (0 when not from a file).
struct SourceMark {
  std::string file;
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

enum class JointType {
  revolute,       ///< point P_i of body i coincides with point P_j of body j (2 equations)
  translational,  ///< P_j stays on the line through P_i along axis_i (body i), no relative rotation (2)
  fixed,          ///< weld: points coincide and relative angle constant (3)
};

/// Number of constraint equations of a joint type.
int jointRows(JointType type);
const char* jointTypeName(JointType type);

struct Joint {
  std::string name;
  JointType type = JointType::revolute;
  int body_i = kGround;            ///< index into Model::bodies or kGround
  int body_j = kGround;
  Vec2 point_i = Vec2::Zero();     ///< s_P_i, in body i's frame (global for the ground)
  Vec2 point_j = Vec2::Zero();     ///< s_P_j, in body j's frame
  Vec2 axis_i = Vec2::UnitX();     ///< translational: sliding axis in body i's frame (unit)
  double angle = 0.0;              ///< translational/fixed: phi_j - phi_i held constant
  SourceMark mark;
};

enum class LoadType {
  force,   ///< constant force at a body point
  torque,  ///< constant torque on a body
};

struct Load {
  std::string name;
  LoadType type = LoadType::force;
  int body = 0;
  Vec2 point = Vec2::Zero();   ///< force: point of application in the body's frame
  Vec2 force = Vec2::Zero();   ///< force: components, global axes unless body_frame
  bool body_frame = false;     ///< force: components in the body's frame (they turn with it)
  double torque = 0.0;         ///< torque: counter-clockwise positive [N m]
  SourceMark mark;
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
  double t_end = 5.0;
  double report_step = 0.05;
  double tol = 1e-4;       ///< RKF45 error tolerance (relative and absolute)
  double nr_tol = 1e-3;    ///< Newton–Raphson tolerance of the position analysis
  int nr_max_iter = 25;
  std::string solver = "proposed";
  std::string ordering = "sloan";
  long max_steps = 10000000;
};

struct Model {
  std::string name;
  SourceMark mark;             ///< the file as a whole
  Vec2 gravity = Vec2(0.0, -9.81);
  std::vector<Body> bodies;
  std::vector<Joint> joints;
  std::vector<Load> loads;
  std::vector<Subsystem> subsystems;  ///< empty, or every body in exactly one
  Settings settings;

  /// Index of the body called name, kGround for "ground", -2 when there is none.
  int findBody(const std::string& name) const;
  /// Name of a body index ("ground" for kGround).
  std::string bodyName(int index) const;
  int numConstraints() const;
  /// Checks every value; throws ModelError naming the element and its place.
  void validate() const;
};

}  // namespace skymbd
