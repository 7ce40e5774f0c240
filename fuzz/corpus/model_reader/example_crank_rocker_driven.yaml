# skymbd model (schema: docs/model-format.md)
# Crank-rocker four-bar driven at constant speed. Units SI (m, kg, s, N, rad).
# Geometry: ground pivots O2 = (0, 0) and O4 = (0.4, 0); crank O2B = 0.1 m, coupler BC = 0.35 m,
# rocker O4C = 0.3 m, ground O2O4 = 0.4 m. Grashof: shortest + longest = 0.1 + 0.4 = 0.5 <=
# 0.35 + 0.3 = 0.65, and the shortest link is the crank, so the crank turns fully and the rocker
# rocks: its angle from the x axis swings between 101.4 and 141.4 deg; the transmission angle
# (between coupler and rocker) stays between 54.3 and 100.3 deg.
# Initial state: crank along +x (theta = 0), B = (0.1, 0); open assembly with C above the ground
# line, C = (0.304166666667, 0.284281501724).
# The driver "motor" holds the crank's angle at 2 pi t (one turn a second, counter-clockwise): the
# model has no degrees of freedom (9 coordinates, 8 joint equations + 1 driver equation), so
# `skymbd run` does a kinematic analysis at each report time. Its effort (--reactions:
# motor.effort) is the torque the motor applies to the crank, inverse dynamics under gravity.
# Uniform bars of 2 kg/m (m = 2 L, J = m L^2 / 12), frame at the midpoint, x from the first named
# point to the second.
name: crank_rocker_driven
gravity: [0, -9.81]
bodies:
  - {name: crank, mass: 0.2, inertia: 0.000166666666667, position: [0.05, 0], angle: 0}                          # O2B
  - {name: coupler, mass: 0.7, inertia: 0.00714583333333, position: [0.202083333333, 0.142140750862], angle: 0.947969741383}  # BC
  - {name: rocker, mass: 0.6, inertia: 0.0045, position: [0.352083333333, 0.142140750862], angle: 1.89593948277}   # O4C
joints:
  - {name: O2, type: revolute, body_i: ground, point_i: [0, 0], body_j: crank, point_j: [-0.05, 0]}
  - {name: B, type: revolute, body_i: crank, point_i: [0.05, 0], body_j: coupler, point_j: [-0.175, 0]}
  - {name: C, type: revolute, body_i: coupler, point_i: [0.175, 0], body_j: rocker, point_j: [0.15, 0]}
  - {name: O4, type: revolute, body_i: ground, point_i: [0.4, 0], body_j: rocker, point_j: [-0.15, 0]}
drivers:
  - name: motor
    type: joint
    joint: O2                   # phi_crank - phi_ground = f(t)
    position: "2*pi*t"          # rad; f' = 2 pi rad/s, f'' = 0
simulation:
  t_end: 2                      # two turns
  report_step: 0.01
