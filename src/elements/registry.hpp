// The one list of element types. Each entry of a type list is an element struct of the
// contract (element.hpp); its position is its enum value in model.hpp (checked at compile time).
// The model file reader, the writer, validation, the System's evaluation and the tests' sweep
// over every element all go through these tables.
#pragma once

#include "elements/element.hpp"

#include <vector>

namespace skymbd::elements {

/// What the rest of the code knows of a constraint element type.
struct ConstraintTypeInfo {
  const char* name;
  std::vector<const char*> aliases;  ///< other names the model file accepts
  int rows;
  std::vector<const char*> fields;   ///< fields beyond name, type (and body_i, body_j for joints)
  void (*evaluate)(const ConstraintElement&, const ConstraintView&);
};

/// What the rest of the code knows of a force element type.
struct ForceTypeInfo {
  const char* name;
  int bodies;                        ///< 1: body; 2: body_i and body_j
  std::vector<const char*> fields;   ///< fields beyond name and type
  void (*read)(const FieldSource&, Load&);
  void (*write)(const Load&, FieldSink&);
  void (*evaluate)(const Load&, const ForceView&);
  double (*potential)(const Load&, const Frame* const[2], double t);
  void (*power)(const Load&, const Frame* const[2], double t, double& dissipated, double& input);
  /// True when the load does work that its potential does not account for (power's terms).
  bool (*uncountedWork)(const Load&);
};

int numJointTypes();
const ConstraintTypeInfo& jointType(JointType t);
/// The joint type called name (or one of its aliases); false when there is none.
bool jointTypeByName(const std::string& name, JointType& t);
void readJoint(const FieldSource& src, Joint& j);
void writeJoint(const Joint& j, FieldSink& out);
/// Fills in the fields of joints and loads that were left unset and default to a value at the
/// model's initial state (Joint::angle, Load::free_length, Load::free_angle): what a model file's
/// reader does after each element, and System for a model built in code. Set fields are kept.
void complete(Model& m);

int numDriverTypes();
const ConstraintTypeInfo& driverType(DriverType t);
bool driverTypeByName(const std::string& name, DriverType& t);
void readDriver(const FieldSource& src, Driver& d);
void writeDriver(const Driver& d, FieldSink& out);

int numForceTypes();
const ForceTypeInfo& forceType(LoadType t);
bool forceTypeByName(const std::string& name, LoadType& t);

/// Element-specific checks of every joint, driver and load (a gear's carrier, a driver's
/// joint, an axis of unit length, ...): throws ModelError at the element's mark.
void validate(const Model& m);

/// The constraint element c (joints, then drivers) of a model: its data and its type.
ConstraintElement constraintElement(const Model& m, int c);
const ConstraintTypeInfo& constraintType(const Model& m, int c);

}  // namespace skymbd::elements
