bodies:
  - {name: a, mass: 