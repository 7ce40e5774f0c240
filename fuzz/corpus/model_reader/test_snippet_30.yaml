drivers:
  - {name: d, type: joint, joint: J1, position: "sin(t"}
