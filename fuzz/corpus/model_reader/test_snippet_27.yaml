forces:
  - {name: f, type: torque, body: a, torque: "5*sin("}
