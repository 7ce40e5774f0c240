forces:
  - {name: f, type: torque, body: a, torque: "x*t"}
