forces:
  - {type: spring, body: a}
