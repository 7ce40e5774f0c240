# skymbd model (schema: docs/model-format.md)
# Quarter car with a double-wishbone suspension, seen from the front (x outwards from the car's
# centre line, y up), settling under gravity. Units SI (m, kg, s, N, rad).
# Bodies: the chassis (a quarter of the car's sprung mass, 250 kg) slides vertically on a
# translational joint to the ground and does not roll; lower and upper wishbones (arms) pinned to
# the chassis; the upright (wheel carrier) with its wheel, hub and brake (unsprung, 35 kg: in this
# view the wheel's spin axis lies in the plane, so the wheel moves with the upright) joined to both
# arms by ball joints (revolute in the plane).
# Geometry at the start (global):
#   chassis centre of mass (0, 0.7)
#   lower arm: inner pivot A = (0.15, 0.25) on the chassis, outer ball joint B = (0.55, 0.2)
#   upper arm: inner pivot C = (0.25, 0.55) on the chassis, outer ball joint D = (0.5, 0.55)
#   upright: centre of mass at the wheel centre W = (0.65, 0.3), B and D at W + (-0.1, -0.1) and
#   W + (-0.15, 0.25) (a short upper arm: the wheel gains negative camber as it rises)
#   strut (spring_damper): from S = (0.35, 0.8) on the chassis to T = (0.4, 0.21875) on the lower
#   arm (5/8 of the way from A to B), 0.583397 m long; 60 kN/m, free length 0.623397 m (40 mm of
#   preload, 2400 N), 6000 N s/m
#   tyre (spring_damper): radial, from the road point (0.65, 0) below W to W; 200 kN/m, free length
#   0.3 m (the unloaded radius: the tyre just touches the road), 200 N s/m. The road is the ground.
# Released at rest from this position, the car sinks onto its springs (66 mm at the chassis, to
# y = 0.6337; 14.5 mm in the tyre), undershoots by 17 mm, bounces once (about 1.3 Hz) and is within
# 1 mm of its ride height after 1 s; `skymbd statics` finds that ride height directly.
# 2 degrees of freedom: the chassis's heave and the wheel's hop.
# Arms: uniform bars (J = m L^2 / 12), frame at the midpoint, x from the inner to the outer joint.
name: suspension
gravity: [0, -9.81]
bodies:
  - {name: chassis, mass: 250, inertia: 20, position: [0, 0.7]}
  - {name: lower_arm, mass: 6, inertia: 0.08125, position: [0.35, 0.225], angle: -0.124354994547}  # AB, 0.403113 m
  - {name: upper_arm, mass: 4, inertia: 0.0208333333333, position: [0.375, 0.55], angle: 0}        # CD, 0.25 m
  - {name: upright, mass: 35, inertia: 0.9, position: [0.65, 0.3]}
joints:
  - {name: heave, type: translational, body_i: ground, point_i: [0, 0.7], axis: [0, 1], body_j: chassis, point_j: [0, 0]}
  - {name: A, type: revolute, body_i: chassis, point_i: [0.15, -0.45], body_j: lower_arm, point_j: [-0.201556443707, 0]}
  - {name: C, type: revolute, body_i: chassis, point_i: [0.25, -0.15], body_j: upper_arm, point_j: [-0.125, 0]}
  - {name: B, type: revolute, body_i: lower_arm, point_i: [0.201556443707, 0], body_j: upright, point_j: [-0.1, -0.1]}
  - {name: D, type: revolute, body_i: upper_arm, point_i: [0.125, 0], body_j: upright, point_j: [-0.15, 0.25]}
forces:
  - name: strut
    type: spring_damper
    body_i: chassis
    point_i: [0.35, 0.1]          # S, in the chassis frame
    body_j: lower_arm
    point_j: [0.0503891109269, 0] # T, in the lower arm's frame
    stiffness: 60000              # N/m
    free_length: 0.623396573953   # m: 0.04 m longer than at the start
    damping: 6000                 # N s/m
  - name: tyre
    type: spring_damper
    body_i: ground
    point_i: [0.65, 0]            # the road below the wheel centre (global)
    body_j: upright
    point_j: [0, 0]               # W
    stiffness: 200000             # N/m
    free_length: 0.3              # m
    damping: 200                  # N s/m
simulation:
  t_end: 2
  report_step: 0.005
