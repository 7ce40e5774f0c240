dimension: 3
bodies:
  - {name: door, mass: 20, inertia: [6.6693, 1.0693, 7.7333], position: [0.4, 1, 0]}
joints:
  - {name: hinge, type: revolute, body_i: ground, point_i: [0, 1, 0], axis_i: [0, 1, 0], body_j: door, point_j: [-0.4, 0, 0]}
forces:
  - {name: closer, type: rotational_spring_damper, joint: hinge, stiffness: 15, damping: 4}
  - {name: push, type: force, body: door, point: [0.4, 0, 0], force: [0, 0, "step(t, 0, 10, 0.5, 0)"]}
