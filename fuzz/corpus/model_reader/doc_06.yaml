bodies:
  - {name: rod, mass: 1, inertia: 0.0833333333333, position: [0.5, 0]}
  - {name: bob, mass: 2, inertia: 0.01, position: [1.1, 0]}
joints:
  - {name: pivot, type: revolute, body_i: ground, point_i: [0, 0], body_j: rod, point_j: [-0.5, 0]}
  - {name: glue, type: weld, body_i: rod, point_i: [0.5, 0], body_j: bob, point_j: [-0.1, 0], angle: 0}
