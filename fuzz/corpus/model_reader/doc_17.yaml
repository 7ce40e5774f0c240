subsystems:
  - {name: S1, bodies: [link1, link2, link3]}
  - {name: S2, bodies: [link4, link5, link6]}
