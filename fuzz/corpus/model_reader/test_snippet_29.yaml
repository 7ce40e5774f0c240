forces:
  - {name: f, type: force, body: a, force: [0, "2*q"]}
