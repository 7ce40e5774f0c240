forces:
  - {name: s, type: spring_damper, body_i: a, body_j: a, stiffness: 1}
