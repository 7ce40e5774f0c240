bodies:
  - {name: a, mass: 1, inertia: 0.1, position: [0.5, 0], angle: 0.25}
  - {name: b, mass: 1, inertia: 0.1, position: [1.5, 0], angle: 0.75}
joints:
  - {name: p, type: prismatic, body_i: a, point_i: [0, 0], axis: [3, 4], body_j: b, point_j: [0, 0]}
  - {name: w, type: weld, body_i: ground, point_i: [0, 0], body_j: a, point_j: [-0.5, 0], angle: 0.2}
forces:
  - {type: force, body: b, force: [1, 2], frame: body}
  - {name: m, type: torque, body: a, torque: -3}
simulation: {solver: conventional, ordering: rcm}
