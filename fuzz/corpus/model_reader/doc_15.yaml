bodies:
  - {name: block, mass: 1, inertia: 0.01, position: [0, -1]}
joints:
  - {name: guide, type: translational, body_i: ground, point_i: [0, 0], axis: [0, 1], body_j: block, point_j: [0, 0]}
forces:
  - name: spring
    type: spring_damper
    body_i: ground
    point_i: [0, 0]      # global: body_i is the ground
    body_j: block
    point_j: [0, 0]
    stiffness: 100       # N/m
    free_length: 0.8     # m
    damping: 2           # N s/m
