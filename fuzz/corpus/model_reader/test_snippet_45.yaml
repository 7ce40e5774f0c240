forces:
  - {name: s, type: spring, body_i: a, body_j: b}
