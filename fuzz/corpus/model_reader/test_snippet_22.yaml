forces:
  - {name: "t", type: torque, body: b, torque: 2}
,
