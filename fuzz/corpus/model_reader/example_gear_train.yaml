# skymbd model (schema: docs/model-format.md)
# A gear train of three spur gears on fixed axles, driven by a motor torque on the first and loaded
# by a viscous brake on the last. Units SI (m, kg, s, N, rad).
# Geometry: pitch radii r1 = 0.05 m (pinion), r2 = 0.1 m (idler), r3 = 0.15 m (output); centres on
# the x axis at O1 = (0, 0), O2 = (0.15, 0) = r1 + r2 and O3 = (0.4, 0) = O2 + r2 + r3, so each
# pair meshes. Gears as steel discs 10 mm thick (7850 kg/m^3): m = 7850 pi r^2 0.01,
# J = m r^2 / 2. Each gear turns on a revolute joint to the ground at its centre.
# Meshes (external gears turn opposite ways): ratio = w_j / w_i = -r_i / r_j,
#   pinion -> idler  -0.05 / 0.1 = -0.5,   idler -> output  -0.1 / 0.15 = -2/3,
# so the output turns the pinion's way at a third of its speed, and the idler turns the other way.
# Load: the motor torque on the pinion rises smoothly from 0 to 2 N m over the first 0.2 s
# (ADAMS' cubic step); the brake is a rotational damper of 0.5 N m s/rad on the output. The
# output sees 3 x 2 = 6 N m, so it runs up to 6 / 0.5 = 12 rad/s (the pinion to 36 rad/s, the
# idler to -18 rad/s) with a time constant J_eff / c = 0.0971 / 0.5 = 0.19 s, J_eff the inertia of
# the train seen at the output: J3 + J2 (3/2)^2 + J1 3^2.
name: gear_train
gravity: [0, -9.81]
bodies:
  - {name: pinion, mass: 0.616538, inertia: 0.000770672, position: [0, 0]}
  - {name: idler, mass: 2.46615, inertia: 0.0123308, position: [0.15, 0]}
  - {name: output, mass: 5.54884, inertia: 0.0624244, position: [0.4, 0]}
joints:
  - {name: axle1, type: revolute, body_i: ground, point_i: [0, 0], body_j: pinion, point_j: [0, 0]}
  - {name: axle2, type: revolute, body_i: ground, point_i: [0.15, 0], body_j: idler, point_j: [0, 0]}
  - {name: axle3, type: revolute, body_i: ground, point_i: [0.4, 0], body_j: output, point_j: [0, 0]}
  # phi_j - phi_c = ratio (phi_i - phi_c) + angle, the carrier c being the ground (the default)
  - {name: mesh12, type: gear, body_i: pinion, body_j: idler, ratio: -0.5}
  - {name: mesh23, type: gear, body_i: idler, body_j: output, ratio: -0.666666666666667}
forces:
  - {name: motor, type: torque, body: pinion, torque: "step(t, 0, 0, 0.2, 2)"}   # N m, counter-clockwise
  - {name: brake, type: rotational_spring_damper, body_i: ground, body_j: output, damping: 0.5}   # N m s/rad
simulation:
  t_end: 2
  report_step: 0.01
