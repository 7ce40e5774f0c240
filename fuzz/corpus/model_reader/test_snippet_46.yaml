forces:
  - {name: f, type: torque, body: a, torque: "2*t + x"}
