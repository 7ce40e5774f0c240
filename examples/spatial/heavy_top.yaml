# skymbd spatial model (docs/model-format.md), written by validation/simbody_ref:
#   simbody_ref heavy-top --t-end 5 --dt 0.01 --model FILE.yaml
# (the same command with -o REF.csv [--accuracy A] writes Simbody's trajectory of exactly this
# mechanism and initial state; validation/README.md)
#
# heavy symmetric top: 1 kg, inertia about the centre of mass I1 = I2 = 2e-3, I3 = 3e-3 kg m^2
# (symmetry axis body z), centre of mass 0.05 m from the fixed point along body z, on a
# spherical joint at the origin. Its axis is tilted 0.5 rad from the vertical (global y) towards
# -x; it spins at w.k = 60 rad/s about its axis k and precesses at 1.5 rad/s about +y, with no
# nutation rate at t = 0: w = 1.5 y + (60 - 1.5 cos 0.5) k.
dimension: 3
name: heavy_top
gravity: [0, -9.8100000000000005, 0]
bodies:
  - {name: top, mass: 1, inertia: [0.002, 0.002, 0.0030000000000000001, 0, 0, 0], position: [-0.023971276930210145, 0.043879128094518632, 0], orientation: [0.68512454376747678, -0.68512454376747667, -0.17494101728127345, 0.17494101728127345], velocity: [0, 0, 0.035956915395315203], angular_velocity: [-28.134429077646249, 52.999726984021244, 0]}
joints:
  - {name: tip, type: spherical, body_i: ground, body_j: top, point_i: [0, 0, 0], point_j: [0, 0, -0.050000000000000003]}
simulation: {t_end: 5, report_step: 0.01}
