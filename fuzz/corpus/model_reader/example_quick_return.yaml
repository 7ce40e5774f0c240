# skymbd model (schema: docs/model-format.md)
# Crank and slotted lever quick-return mechanism (a shaper), crank driven at constant speed.
# Units SI (m, kg, s, N, rad).
# Geometry: the slotted lever turns about O = (0, 0) on the ground; the crank turns about
# C = (0, 0.3) on the ground, crank radius CP = 0.1 m. The crank pin P slides in the slot, a line
# along the lever through O (point_on_line: P stays on the lever's x axis, the crank free to turn
# relative to it). Lever OQ = 0.6 m; link QR = 0.2 m from the lever's tip Q to the ram's pin R;
# the ram slides on a horizontal guide at height y = 0.62 m.
# The lever swings +-asin(0.1 / 0.3) = +-19.47 deg about the vertical, at its extremes when OP is
# tangent to the crank circle: the crank turns 218.9 deg while the ram moves left (the slow
# cutting stroke) and 141.1 deg while it moves back (quick return), a time ratio of 1.55. Ram
# stroke 2 x 0.6 x sin(19.47 deg) = 0.4 m (R from x = -0.0075 to 0.3925).
# Initial state: crank along +x (theta = 0), P = (0.1, 0.3), lever at atan2(0.3, 0.1) = 71.57 deg,
# Q = (0.18973665961, 0.56920997883), R = (0.383180123572, 0.62).
# The driver holds the crank's angle at 2 pi t (one turn a second, counter-clockwise): no degrees
# of freedom (12 coordinates, 11 joint equations + 1 driver equation), so `skymbd run` does a
# kinematic analysis; motor.effort (--reactions) is the crank torque the motion needs.
# Bars of 3 kg/m (m = 3 L, J = m L^2 / 12), frame at the midpoint, x from the first named point to
# the second; the ram is a 5 kg block.
name: quick_return
gravity: [0, -9.81]
bodies:
  - {name: crank, mass: 0.3, inertia: 0.00025, position: [0.05, 0.3], angle: 0}                                 # CP
  - {name: lever, mass: 1.8, inertia: 0.054, position: [0.0948683298051, 0.284604989415], angle: 1.2490457724}  # OQ
  - {name: link, mass: 0.6, inertia: 0.002, position: [0.286458391591, 0.594604989415], angle: 0.256762069204}  # QR
  - {name: ram, mass: 5, inertia: 0.05, position: [0.383180123572, 0.62]}
joints:
  - {name: C, type: revolute, body_i: ground, point_i: [0, 0.3], body_j: crank, point_j: [-0.05, 0]}
  - {name: O, type: revolute, body_i: ground, point_i: [0, 0], body_j: lever, point_j: [-0.3, 0]}
  - name: slot                  # P (the crank's end) on the lever's centre line
    type: point_on_line
    body_i: lever
    point_i: [0, 0]             # a point of the line, in the lever's frame
    axis: [1, 0]                # the line's direction in the lever's frame (turns with it)
    body_j: crank
    point_j: [0.05, 0]          # P
  - {name: Q, type: revolute, body_i: lever, point_i: [0.3, 0], body_j: link, point_j: [-0.1, 0]}
  - {name: R, type: revolute, body_i: link, point_i: [0.1, 0], body_j: ram, point_j: [0, 0]}
  - {name: guide, type: translational, body_i: ground, point_i: [0, 0.62], axis: [1, 0], body_j: ram, point_j: [0, 0]}
drivers:
  - {name: motor, type: joint, joint: C, position: "2*pi*t"}   # rad
simulation:
  t_end: 2
  report_step: 0.005
