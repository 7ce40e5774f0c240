bodies:
  - {name: a, mass: 2, inertia: 0.5, position: [1, 2]}
