dimension: 3
name: spatial_double_pendulum
gravity: [0, -9.81, 0]
bodies:
  - {name: upper, mass: 1, inertia: [5.0e-5, 0.0833583333333, 0.0833583333333], position: [0.5, 0, 0]}
  - name: lower
    mass: 1
    inertia: [5.0e-5, 0.0833583333333, 0.0833583333333]   # principal: body x along the rod
    position: [1, -0.5, 0]
    orientation: {axis: [0, 0, 1], angle: -1.5707963267948966}   # body x points down (-y)
    velocity: [0, 0, -0.5]            # global: the centre's velocity, w x (0, -0.5, 0)
    angular_velocity: [1, 0, 0]       # global axes
joints:
  - {name: J1, type: spherical, body_i: ground, point_i: [0, 0, 0], body_j: upper, point_j: [-0.5, 0, 0]}
  - {name: J2, type: spherical, body_i: upper, point_i: [0.5, 0, 0], body_j: lower, point_j: [-0.5, 0, 0]}
simulation: {t_end: 2, report_step: 0.01}
