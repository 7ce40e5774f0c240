bodies:
  - {name: a, mass: 1, inertia: 1, position: [0, 0]}
forces:
  - {name: t, type: torque, body: a, torque: "2"}
