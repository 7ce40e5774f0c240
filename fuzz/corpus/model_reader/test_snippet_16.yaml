subsystems:
  - {name: S1, bodies: [a, b, ground]}
