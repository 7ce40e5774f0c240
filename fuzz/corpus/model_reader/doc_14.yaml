bodies:
  - {name: rod, mass: 1, inertia: 0.0833333333333, position: [0.5, 0]}
joints:
  - {name: pivot, type: revolute, body_i: ground, point_i: [0, 0], body_j: rod, point_j: [-0.5, 0]}
forces:
  - {name: push, type: force, body: rod, point: [0.5, 0], force: [0, 2]}                  # global components
  - {name: thrust, type: force, body: rod, point: [0.5, 0], force: [0, 1], frame: body}   # turns with the rod
  - {name: motor, type: torque, body: rod, torque: 0.3}                                    # N m, counter-clockwise
  - {name: gust, type: force, body: rod, point: [0.5, 0], force: ["2*exp(-t)", 0]}        # N, dies away
  - {name: pulse, type: torque, body: rod, torque: "step(t, 0, 0, 0.5, 3) * cos(4*t)"}    # N m
