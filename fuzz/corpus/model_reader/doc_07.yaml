bodies:
  - {name: bob, mass: 1, inertia: 0.001, position: [0.8, -0.6]}
joints:
  - {name: string, type: distance, body_i: ground, point_i: [0, 0], body_j: bob, point_j: [0, 0], distance: 1}
