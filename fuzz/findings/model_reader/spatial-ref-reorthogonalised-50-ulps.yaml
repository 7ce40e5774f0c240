# skymbd model (schema: docs/model-format.md, spatial models)
dimension: 3
name: spatial-chain3
gravity: [0, -9.81, 0]
bodies:
  - {name: link1, mass: 1, inertia: [5e-05, 0.08335833333333333, 0.08335833333333333, 0, 0, 0], position: [0.5, 0, 0], orientation: [1, 0, 0, 0], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
  - {name: link2, mass: 1, inertia: [5e-05, 0.08335833333333333, 0.08335833333333333, 0, 0, 0], position: [1.5, 0, 0], orientation: [1, 0, 0, 0], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
  - {name: link3, mass: 1, inertia: [5e-05, 0.08335833333333333, 0.08335833333333333, 0, 0, 0], position: [2.5, 0, 0], orientation: [1, 0, 0, 0], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
joints:
  - {name: J1, type: revolute, body_i: ground, body_j: link1, point_i: [0, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 8, 1], axis_j: [0, 0, 1], ref_i: [0, 1, 0], ref_j: [5, 1, 0]}
  - {name: J2, type: revolute, body_i: link1, body_j: link2, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 1], axis_j: [0, 0, 1], ref_i: [0, 1, 0], ref_j: [0, 1, 0]}
  - {name: J3, type: revolute, body_i: link2, body_j: link3, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 1], axis_j: [0, 1, 1], ref_i: [0, 1, 0], ref_j: [0, 1, 0]}
simulation: {t_end: 5, report_step: 0.05, tol: 1e-04, nr_tol: 0.001}
