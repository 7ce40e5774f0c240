# skymbd model (schema: docs/model-format.md)
name: fourbar
gravity: [0, -9.81]
bodies:
  - {name: crank, mass: 1, inertia: 0.08333333333333333, position: [0, 0.5], angle: 1.5707963267948966}
  - {name: coupler, mass: 3, inertia: 2.25, position: [1.3075311374099094, 1.7350934122297295], angle: 0.5121611931861502}
  - {name: follower, mass: 2.5, inertia: 1.3020833333333333, position: [2.8075311374099092, 1.2350934122297295], angle: 1.7253864163355368}
joints:
  - {name: A, type: revolute, body_i: ground, body_j: crank, point_i: [0, 0], point_j: [-0.5, 0]}
  - {name: B, type: revolute, body_i: crank, body_j: coupler, point_i: [0.5, 0], point_j: [-1.5, 0]}
  - {name: C, type: revolute, body_i: coupler, body_j: follower, point_i: [1.5, 0], point_j: [1.25, 0]}
  - {name: D, type: revolute, body_i: follower, body_j: ground, point_i: [-1.25, 0], point_j: [10, 0]}
simulation: {t_end: 5, report_step: 0.02, tol: 1e-04, nr_tol: 0.001}
