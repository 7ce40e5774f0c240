drivers:
  - {name: d, type: joint, joint: J9, position: "t"}
