subsystems:
  - {name: S1, bodies: [a, b]}
  - {name: S2, bodies: [b]}
