bodies:
  - {name: pinion, mass: 1, inertia: 0.005, position: [0, 0]}
  - {name: wheel, mass: 4, inertia: 0.08, position: [0.3, 0]}
joints:
  - {name: P, type: revolute, body_i: ground, point_i: [0, 0], body_j: pinion, point_j: [0, 0]}
  - {name: W, type: revolute, body_i: ground, point_i: [0.3, 0], body_j: wheel, point_j: [0, 0]}
  - {name: mesh, type: gear, body_i: pinion, body_j: wheel, ratio: -0.5}   # -0.1 / 0.2: the wheel turns back at half speed
forces:
  - {name: motor, type: torque, body: pinion, torque: 1}
