drivers:
  - {name: d1, type: joint, joint: J1, position: "t"}
  - {name: d2, type: joint, joint: J1, position: "2*t"}
