forces:
  - {type: torque, body: a, torque: 1, point: [0, 0]}
