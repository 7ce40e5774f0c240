drivers:
  - {name: d, type: joint, joint: J1, body: a, position: 0}
