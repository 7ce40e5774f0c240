drivers:
  - {name: J1, type: joint, joint: J1, position: "t"}
