bodies:
  - {name: upper, mass: 1, inertia: 0.0833333333333, position: [0.5, 0]}
  - {name: lower, mass: 1, inertia: 0.0833333333333, position: [1.5, 0]}
joints:
  - {name: J1, type: revolute, body_i: ground, point_i: [0, 0], body_j: upper, point_j: [-0.5, 0]}
  - {name: J2, type: revolute, body_i: upper, point_i: [0.5, 0], body_j: lower, point_j: [-0.5, 0]}
