  - {name: W, type: fixed, body_i: b, body_j: ground, point_i: [0, 0], point_j: [1.5, 0]}
drivers:
  - {name: d, type: joint, joint: W, position: "t"}
