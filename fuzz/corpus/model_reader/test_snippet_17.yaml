subsystems:
  - {name: S1, bodies: [a]}
  - {name: S1, bodies: [b]}
