forces:
  - {name: "say \"hi\"", type: torque, body: b, torque: 2}
