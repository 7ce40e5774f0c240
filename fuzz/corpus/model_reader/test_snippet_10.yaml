forces:
  - {type: force, body: a, force: [1, 0], frame: local}
