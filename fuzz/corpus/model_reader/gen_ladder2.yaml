# skymbd model (schema: docs/model-format.md)
name: ladder2
gravity: [0, -9.81]
bodies:
  - {name: a1, mass: 1.0020729336158616, inertia: 0.08385264174303493, position: [0.5, 0.03221088436188455], angle: 0.06433286967845939}
  - {name: b1, mass: 0.9754340494362109, inertia: 0.0773414817403741, position: [0.5363399030356395, -0.9366250585687707], angle: -0.07516565404577502}
  - {name: a2, mass: 1.0005820271571935, inertia: 0.08347892482796504, position: [1.5, 0.08148337086130755], angle: 0.0341099692461181}
  - {name: b2, mass: 0.9545405528915396, inertia: 0.07247728316110817, position: [1.4966273751042558, -1.029469496237218], angle: -0.1180677088537457}
joints:
  - {name: A0, type: revolute, body_i: ground, point_i: [0, 0], body_j: a1, point_j: [-0.5010364668079308, 0]}
  - {name: B0, type: revolute, body_i: ground, point_i: [0.05, -0.9], body_j: b1, point_j: [-0.48771702471810546, 0]}
  - {name: A1, type: revolute, body_i: a1, point_i: [0.5010364668079308, 0], body_j: a2, point_j: [-0.5002910135785967, 0]}
  - {name: B1, type: revolute, body_i: b1, point_i: [0.48771702471810546, 0], body_j: b2, point_j: [-0.4772702764457698, 0]}
simulation: {t_end: 5, report_step: 0.05, tol: 1e-04, nr_tol: 0.001}
