forces:
  - {type: torque, body: "x\ny", torque: 1}
