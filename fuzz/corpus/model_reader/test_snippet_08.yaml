forces:
  - {type: torque, body: ground, torque: 1}
