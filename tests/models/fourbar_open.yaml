# A four-bar whose links cannot close: ground pivots 4 apart, crank, coupler and follower 1 long
# each (1 + 1 + 1 < 4). Gruebler: 3 bodies, 9 coordinates, 4 revolutes = 8 rows: 1 degree of
# freedom, but no configuration satisfies the joints: the initial position analysis fails.
# Used by tests/cli/check_test.cpp.
name: fourbar_open
gravity: [0, -9.81]
bodies:
  - {name: crank, mass: 1, inertia: 0.08333333333333333, position: [0.25, 0.4330127018922193], angle: 1.0471975511965976}
  - {name: coupler, mass: 1, inertia: 0.08333333333333333, position: [1.5, 0.8660254037844386], angle: 0}
  - {name: follower, mass: 1, inertia: 0.08333333333333333, position: [3.75, 0.4330127018922193], angle: 2.0943951023931953}
joints:
  - {name: A, type: revolute, body_i: ground, body_j: crank, point_i: [0, 0], point_j: [-0.5, 0]}
  - {name: B, type: revolute, body_i: crank, body_j: coupler, point_i: [0.5, 0], point_j: [-0.5, 0]}
  - {name: C, type: revolute, body_i: coupler, body_j: follower, point_i: [0.5, 0], point_j: [0.5, 0]}
  - {name: D, type: revolute, body_i: follower, body_j: ground, point_i: [-0.5, 0], point_j: [4, 0]}
simulation: {t_end: 0.5, report_step: 0.01}
