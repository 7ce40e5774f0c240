bodies:
  - {name: rack, mass: 2, inertia: 0.2, position: [0, 0]}
  - {name: pinion, mass: 0.5, inertia: 0.0025, position: [0, 0.1]}
joints:
  - {name: guide, type: translational, body_i: ground, point_i: [0, 0], axis: [1, 0], body_j: rack, point_j: [0, 0]}
  - {name: bearing, type: revolute, body_i: ground, point_i: [0, 0.1], body_j: pinion, point_j: [0, 0]}
  - {name: mesh, type: rack_pinion, body_i: rack, point_i: [0, 0], axis: [1, 0], body_j: pinion, radius: 0.1}   # on the left (+y) of the axis
forces:
  - {name: motor, type: torque, body: pinion, torque: 0.5}
