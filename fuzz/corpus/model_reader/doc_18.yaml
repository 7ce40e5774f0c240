bodies:
  - {name: rod, mass: 1, inertia: 0.0833333333333, position: [0.5, 0]}
joints:
  - {name: pivot, type: revolute, body_i: ground, point_i: [0, 0], body_j: rod, point_j: [-0.5, 0]}
simulation:
  t_end: 10          # s
  report_step: 0.1   # s: 101 rows
  tol: 1.0e-6
  nr_tol: 1.0e-8
  solver: conventional
  ordering: natural
