bodies:
  - {name: rod, mass: 1, inertia: 0.0833333333333, position: [0.5, 0]}
joints:
  - {name: pivot, type: revolute, body_i: ground, point_i: [0, 0], body_j: rod, point_j: [-0.5, 0]}
forces:
  - {name: coil, type: rotational_spring_damper, body_i: ground, body_j: rod, stiffness: 20, free_angle: 0.5, damping: 0.2}
