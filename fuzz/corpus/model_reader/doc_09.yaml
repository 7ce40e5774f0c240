bodies:
  - {name: ladder, mass: 10, inertia: 3.33333333333, position: [0.5, 0.866025403784], angle: 2.09439510239}
joints:
  - {name: floor, type: point_on_line, body_i: ground, point_i: [0, 0], axis: [1, 0], body_j: ladder, point_j: [-1, 0]}
  - {name: wall, type: slot, body_i: ground, point_i: [0, 0], axis: [0, 1], body_j: ladder, point_j: [1, 0]}
simulation: {t_end: 1, report_step: 0.01}
