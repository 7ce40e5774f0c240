name: "odd: name"
gravity: [0.5, -9.80665]
bodies:
  - {name: a, mass: 1.1, inertia: 0.1, position: [0.5, 0.1], angle: 0.1, velocity: [1e-3, -2], angular_velocity: 3}
  - {name: "null", mass: 2, inertia: 0.2, position: [1.5, 0.2], angle: 0.3}
  - {name: "with space", mass: 3, inertia: 0.3, position: [2.5, 0.3], angle: -0.7}
joints:
  - {name: R, type: revolute, body_i: ground, point_i: [0.1, 0.2], body_j: a, point_j: [-0.5, 0]}
  - {name: T, type: translational, body_i: a, point_i: [0.5, 0], axis: [1, 2], body_j: "null", point_j: [0, 0.1]}
  - {name: "F#1", type: fixed, body_i: "null", point_i: [0.5, 0], body_j: with space, point_j: [-0.5, 0], angle: 0.123456789}
forces:
  - {name: f, type: force, body: a, point: [0.25, 0], force: [1, -2], frame: body}
  - {name: g, type: force, body: with space, force: [0, 0.1]}
  - {name: t, type: torque, body: "null", torque: 1.5e-7}
simulation: {t_end: 2.5, report_step: 0.001, tol: 1e-9, nr_tol: 3e-11, solver: conventional, ordering: shuffled}
