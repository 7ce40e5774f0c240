bodies:
  - {name: crank, mass: 1, inertia: 0.0833333333333, position: [0.5, 0]}
joints:
  - {name: O, type: revolute, body_i: ground, point_i: [0, 0], body_j: crank, point_j: [-0.5, 0]}
drivers:
  - {name: motor, type: joint, joint: O, position: "2*pi*t"}   # phi_crank - phi_ground
