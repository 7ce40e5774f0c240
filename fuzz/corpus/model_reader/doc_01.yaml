name: pendulum
gravity: [0, -9.81]
bodies:
  - {name: rod, mass: 1, inertia: 0.0833333333333, position: [0.5, 0]}
joints:
  - {name: pivot, type: revolute, body_i: ground, point_i: [0, 0], body_j: rod, point_j: [-0.5, 0]}
forces: []
simulation: {t_end: 2, report_step: 0.01}
