# A parallelogram linkage with a fifth, parallel link: ground pivots at (0, 0), (1, 0) and (2, 0),
# three parallel cranks of length 1 at 60 degrees, a coupler of length 2 pinned to the tips of
# all three (the middle crank at its centre). Gruebler: 4 bodies, 12 coordinates, 6 revolutes =
# 12 rows: 0 degrees of freedom; but the middle crank moves with the others, so one row is a
# combination of the rest: rank 11, 1 degree of freedom. Used by tests/cli/check_test.cpp.
name: parallelogram5
gravity: [0, -9.81]
bodies:
  - {name: crank1, mass: 1, inertia: 0.08333333333333333, position: [0.25, 0.4330127018922193], angle: 1.0471975511965976}
  - {name: crank2, mass: 1, inertia: 0.08333333333333333, position: [2.25, 0.4330127018922193], angle: 1.0471975511965976}
  - {name: coupler, mass: 2, inertia: 0.6666666666666666, position: [1.5, 0.8660254037844386], angle: 0}
  - {name: link5, mass: 1, inertia: 0.08333333333333333, position: [1.25, 0.4330127018922193], angle: 1.0471975511965976}
joints:
  - {name: A, type: revolute, body_i: ground, body_j: crank1, point_i: [0, 0], point_j: [-0.5, 0]}
  - {name: B, type: revolute, body_i: crank1, body_j: coupler, point_i: [0.5, 0], point_j: [-1, 0]}
  - {name: C, type: revolute, body_i: coupler, body_j: crank2, point_i: [1, 0], point_j: [0.5, 0]}
  - {name: D, type: revolute, body_i: crank2, body_j: ground, point_i: [-0.5, 0], point_j: [2, 0]}
  - {name: E, type: revolute, body_i: ground, body_j: link5, point_i: [1, 0], point_j: [-0.5, 0]}
  - {name: F, type: revolute, body_i: link5, body_j: coupler, point_i: [0.5, 0], point_j: [0, 0]}
simulation: {t_end: 0.5, report_step: 0.01}
