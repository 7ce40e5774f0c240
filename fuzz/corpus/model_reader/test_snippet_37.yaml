drivers:
  - {name: d, type: motor, joint: J1, position: 0}
