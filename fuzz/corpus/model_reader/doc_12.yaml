bodies:
  - {name: cart, mass: 2, inertia: 0.1, position: [0, 0]}
  - {name: arm, mass: 1, inertia: 0.0833333333333, position: [0, -0.5], angle: -1.57079632679}
joints:
  - {name: rail, type: translational, body_i: ground, point_i: [0, 0], axis: [1, 0], body_j: cart, point_j: [0, 0]}
  - {name: hinge, type: revolute, body_i: cart, point_i: [0, 0], body_j: arm, point_j: [-0.5, 0]}
drivers:
  - {name: shaker, type: coordinate, body: cart, coordinate: x, position: "0.1*sin(2*pi*t)"}
