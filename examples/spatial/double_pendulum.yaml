# skymbd spatial model (docs/model-format.md), written by validation/simbody_ref:
#   simbody_ref spatial-double-pendulum --t-end 5 --dt 0.01 --model FILE.yaml
# (the same command with -o REF.csv [--accuracy A] writes Simbody's trajectory of exactly this
# mechanism and initial state; validation/README.md)
#
# spatial double pendulum: 'upper' is a rod of 1 kg and 1 m (a cylinder of radius 0.01 m along
# body x) on a spherical joint J1 at the origin, along +x, turning at w = (0.2, 1, 0.5) rad/s
# (global); 'lower' is a box of 1 kg and 1 x 0.2 x 0.1 m whose edges are turned from its body
# axes by 0.5 rad about (1, 2, 3) (so its inertia in body axes is not diagonal), hanging from
# upper's end (1, 0, 0) on a spherical joint J2 at the centre of one end face, its long axis
# along (0.3, -1, 0.4) (out of the plane), turning at w = (1, -0.5, 0.3) rad/s (global).
dimension: 3
name: spatial_double_pendulum
gravity: [0, -9.8100000000000005, 0]
bodies:
  - {name: upper, mass: 1, inertia: [5.0000000000000002e-05, 0.083358333333333326, 0.083358333333333326, 0, 0, 0], position: [0.5, 0, 0], orientation: [1, 0, 0, 0], velocity: [0, 0.25, -0.5], angular_velocity: [0.20000000000000001, 1, 0.5]}
  - {name: lower, mass: 1, inertia: [0.021520180182949523, 0.071260133401723449, 0.082219686415327009, -0.028549465486014988, 0.016986001523591334, 0.0072147745506715624], position: [1.1341640786499874, -0.44721359549995793, 0.1788854381999832], orientation: [0.63048343343015589, -0.082361643297011108, -0.28582821605268133, -0.71694451025981065], velocity: [0.044721359549995759, 0.36136378539501302, -1.3801315561749643], angular_velocity: [1, -0.5, 0.29999999999999999]}
joints:
  - {name: J1, type: spherical, body_i: ground, body_j: upper, point_i: [0, 0, 0], point_j: [-0.5, 0, 0]}
  - {name: J2, type: spherical, body_i: upper, body_j: lower, point_i: [0.5, 0, 0], point_j: [-0.44316333230624444, -0.20094189999995463, 0.11501571076871792]}
simulation: {t_end: 5, report_step: 0.01}
