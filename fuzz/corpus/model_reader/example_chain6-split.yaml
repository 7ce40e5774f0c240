# skymbd model (schema: docs/model-format.md)
name: chain6-split
gravity: [0, -9.81]
bodies:
  - {name: link1, mass: 1, inertia: 0.08333333333333333, position: [0.5, 0], angle: 0}
  - {name: link2, mass: 1, inertia: 0.08333333333333333, position: [1.5, 0], angle: 0}
  - {name: link3, mass: 1, inertia: 0.08333333333333333, position: [2.5, 0], angle: 0}
  - {name: link4, mass: 1, inertia: 0.08333333333333333, position: [3.5, 0], angle: 0}
  - {name: link5, mass: 1, inertia: 0.08333333333333333, position: [4.5, 0], angle: 0}
  - {name: link6, mass: 1, inertia: 0.08333333333333333, position: [5.5, 0], angle: 0}
joints:
  - {name: J1, type: revolute, body_i: ground, body_j: link1, point_i: [0, 0], point_j: [-0.5, 0]}
  - {name: J2, type: revolute, body_i: link1, body_j: link2, point_i: [0.5, 0], point_j: [-0.5, 0]}
  - {name: J3, type: revolute, body_i: link2, body_j: link3, point_i: [0.5, 0], point_j: [-0.5, 0]}
  - {name: J4, type: revolute, body_i: link3, body_j: link4, point_i: [0.5, 0], point_j: [-0.5, 0]}
  - {name: J5, type: revolute, body_i: link4, body_j: link5, point_i: [0.5, 0], point_j: [-0.5, 0]}
  - {name: J6, type: revolute, body_i: link5, body_j: link6, point_i: [0.5, 0], point_j: [-0.5, 0]}
subsystems:
  - {name: S1, bodies: [link1, link2, link3]}
  - {name: S2, bodies: [link4, link5, link6]}
simulation: {t_end: 5, report_step: 0.05, tol: 1e-04, nr_tol: 0.001, solver: partitioned}
