forces:
  - {name: s, type: spring_damper, body_i: a, body_j: b, stiffness: -1}
