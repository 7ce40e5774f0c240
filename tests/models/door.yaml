# A door on two coaxial hinges: in the plane both are pins at the same point, the hinge axis
# (0, 0). Gruebler: 1 body, 3 coordinates, 2 revolutes = 4 rows: -1 degree of freedom; the
# second hinge repeats the first (both of its rows are combinations of the first's): rank 2,
# 1 degree of freedom (the swing). Used by tests/cli/check_test.cpp.
name: door
gravity: [0, -9.81]
bodies:
  - {name: door, mass: 20, inertia: 1.6666666666666667, position: [0.5, 0], angle: 0}
joints:
  - {name: upper_hinge, type: revolute, body_i: ground, body_j: door, point_i: [0, 0], point_j: [-0.5, 0]}
  - {name: lower_hinge, type: revolute, body_i: ground, body_j: door, point_i: [0, 0], point_j: [-0.5, 0]}
simulation: {t_end: 0.5, report_step: 0.01}
