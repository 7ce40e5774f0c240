subsystems:
  - {name: S1, bodies: [a, zz]}
