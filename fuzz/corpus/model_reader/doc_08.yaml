bodies:
  - {name: rod, mass: 1, inertia: 0.0833333333333, position: [0.5, 1], angle: 0}
joints:
  - name: hanger
    type: revolute_translational
    body_i: ground
    point_i: [0, 0]
    axis: [1, 0]        # the line: the global x axis, moved by distance
    body_j: rod
    point_j: [-0.5, 0]  # the rod's left end
    distance: 1         # 1 m to the left of the axis (+y)
