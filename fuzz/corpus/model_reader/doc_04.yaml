bodies:
  - {name: block, mass: 1, inertia: 0.01, position: [0, 0], angle: -0.5235987756}
joints:
  - name: rail
    type: translational
    body_i: ground
    point_i: [0, 0]
    axis: [0.866025403784, -0.5]   # cos(-30 deg), sin(-30 deg): global, since body_i is the ground
    body_j: block
    point_j: [0, 0]
    angle: -0.5235987756           # phi_block - phi_ground; the default would be the same
