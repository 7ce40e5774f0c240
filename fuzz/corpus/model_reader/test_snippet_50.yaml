bodies:
  - &b {name: a, mass: 1, inertia: 1, position: [0, 0], x: *b}
