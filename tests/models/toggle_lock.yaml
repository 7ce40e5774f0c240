# A non-Grashof four-bar (ground 2, crank 1.5, coupler 1, follower 1) whose crank is driven at
# 1 rad/s from 60 degrees: coupler and follower come in line when cos(crank) = 3/8, at
# t = acos(3/8) - pi/3 = 0.13918 s, and the mechanism locks there. A free pendulum keeps a
# degree of freedom. Used by tests/analysis/redundancy_test.cpp and tests/cli/cli_test.cpp.
name: toggle
gravity: [0, -9.81]
bodies:
  - {name: crank, mass: 1.5, inertia: 0.28125, position: [0.3750000000000001, 0.649519052838329], angle: 1.0471975511965976}
  - {name: coupler, mass: 1, inertia: 0.08333333333333333, position: [1.218509430188346, 1.1243987234497628], angle: -0.35680128017218}
  - {name: follower, mass: 1, inertia: 0.08333333333333333, position: [1.843509430188346, 0.4748796706114337], angle: -1.252466074030045}
  - {name: pend, mass: 1, inertia: 0.1, position: [5, -0.5], angle: -1.5707963267948966}
joints:
  - {name: A, type: revolute, body_i: ground, body_j: crank, point_i: [0, 0], point_j: [-0.75, 0]}
  - {name: B, type: revolute, body_i: crank, body_j: coupler, point_i: [0.75, 0], point_j: [-0.5, 0]}
  - {name: C, type: revolute, body_i: coupler, body_j: follower, point_i: [0.5, 0], point_j: [-0.5, 0]}
  - {name: D, type: revolute, body_i: follower, body_j: ground, point_i: [0.5, 0], point_j: [2, 0]}
  - {name: P, type: revolute, body_i: ground, body_j: pend, point_i: [5, 0], point_j: [-0.5, 0]}
drivers:
  - {name: motor, type: joint, joint: A, position: "1.0471975511965976 + t"}
simulation: {t_end: 0.5, report_step: 0.01}
