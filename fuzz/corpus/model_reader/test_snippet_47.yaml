  - {name: D, type: distance, body_i: a, body_j: b, point_i: [0.1, 0], point_j: [0.2, 0]}
drivers:
  - {name: m, type: joint, joint: J1, position: "0.5*sin(2*pi*t)"}
forces:
  - {name: f, type: force, body: a, force: ["step(t, 0, 0, 1, 3)", -2]}
  - {name: s, type: spring_damper, body_i: ground, point_i: [0, 1], body_j: b, stiffness: 5, damping: 0.1, actuator: "cos(t)"}
