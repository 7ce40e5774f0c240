# skymbd model (schema: docs/model-format.md)
# Slider-crank: crank OB pinned to the ground at O = (0, 0), connecting rod BC, slider C on a
# translational joint to the ground along the x axis. Uniform rods (m = L kg/m * L, J = m L^2/12);
# the frame of each rod is at its midpoint, its x axis from its first named point to the second.
# Initial state: crank at 45 deg turning at 2 pi rad/s (one turn a second), all velocities consistent:
#   B = (0.353553390593, 0.353553390593),  C = (1.811291364305, 0)
# Without an applied torque the mechanism is conservative: the energy reported by the CLI stays
# constant up to the integration tolerance.
name: slider_crank
gravity: [0, -9.81]
bodies:
  - name: crank                 # OB, L = 0.5 m
    mass: 0.5
    inertia: 0.0104166666667    # m L^2 / 12
    position: [0.176776695297, 0.176776695297]
    angle: 0.785398163397       # pi/4
    velocity: [-1.11072073454, 1.11072073454]
    angular_velocity: 6.28318530718
  - name: rod                   # BC, L = 1.5 m
    mass: 1.5
    inertia: 0.28125
    position: [1.08242237745, 0.176776695297]
    angle: -0.23794112483
    velocity: [-2.49083081667, 1.11072073454]
    angular_velocity: -1.5238962757
  - name: slider                # a block, centre on the x axis
    mass: 0.5
    inertia: 0.002
    position: [1.81129136430, 0]
    angle: 0
    velocity: [-2.76022016426, 0]
joints:
  - name: O                     # crank to the ground
    type: revolute
    body_i: ground
    point_i: [0, 0]             # global coordinates on the ground
    body_j: crank
    point_j: [-0.25, 0]
  - name: B                     # crank to rod
    type: revolute
    body_i: crank
    point_i: [0.25, 0]
    body_j: rod
    point_j: [-0.75, 0]
  - name: C                     # rod to slider
    type: revolute
    body_i: rod
    point_i: [0.75, 0]
    body_j: slider
    point_j: [0, 0]
  - name: rail                  # slider moves along the global x axis, without turning
    type: translational
    body_i: ground
    point_i: [0, 0]
    axis: [1, 0]
    body_j: slider
    point_j: [0, 0]
    angle: 0
# To drive the crank, add a constant torque (the energy then grows by the work it does):
# forces:
#   - {name: motor, type: torque, body: crank, torque: 0.5}
simulation:
  t_end: 5
  report_step: 0.01
