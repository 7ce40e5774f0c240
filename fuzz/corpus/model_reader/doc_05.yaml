bodies:
  - {name: rod, mass: 1, inertia: 0.0833333333333, position: [0.5, 0]}
  - {name: collar, mass: 0.2, inertia: 0.001, position: [0.8, 0]}
joints:
  - {name: pivot, type: revolute, body_i: ground, point_i: [0, 0], body_j: rod, point_j: [-0.5, 0]}
  - {name: slide, type: prismatic, body_i: rod, point_i: [0, 0], axis: [1, 0], body_j: collar, point_j: [0, 0]}
