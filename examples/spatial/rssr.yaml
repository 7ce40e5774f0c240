# skymbd spatial model (docs/model-format.md), written by validation/simbody_ref:
#   simbody_ref spatial-fourbar --t-end 5 --dt 0.01 --model FILE.yaml
# (the same command with -o REF.csv [--accuracy A] writes Simbody's trajectory of exactly this
# mechanism and initial state; validation/README.md)
#
# RSSR spatial four-bar: crank (1 kg, 0.3 m, cylinder of radius 0.02 m along body x) on a
# revolute joint A about global z at the origin; coupler (2 kg, a bar of 1.2 x 0.12 x 0.06 m
# along body x, its cross-section turned 30 deg about its length: Iyz != 0) on spherical joints
# B and C at its ends; rocker (1.5 kg, 0.8 m, cylinder of radius 0.02 m along body x) on a
# revolute joint D about global x at (0.2, 0.2, 0.8) (body z is its axis). Gravity, no driver.
# Initial state: crank angle pi/6 from x, crank speed 3 rad/s about +z; rocker angle and speed,
# coupler velocities from the closed loop; coupler spin about its axis B->C 0.5 rad/s.
dimension: 3
name: rssr
gravity: [0, -9.8100000000000005, 0]
bodies:
  - {name: crank, mass: 1, inertia: [0.00020000000000000001, 0.0076, 0.0076, 0, 0, 0], position: [0.12990381056766581, 0.074999999999999983, 0], orientation: [0.9659258262890682, 0, 0, 0.25881904510252068], velocity: [-0.22499999999999995, 0.38971143170299744, 0], angular_velocity: [0, 0, 3]}
  - {name: coupler, mass: 2, inertia: [0.0029999999999999996, 0.24105000000000001, 0.24195, 0, 0, -0.00077942286340598743], position: [0.22990381056766582, -0.21834072684887948, 0.47268474806997129], orientation: [0.61931225960988168, -0.30254335715262526, -0.31801724462317676, -0.65098761452273746], velocity: [-0.22500000000000003, 0.32722707179588706, -0.33814031409849216], angular_velocity: [0.91479377704770115, -0.039610648991701747, 0.66167907014942662]}
  - {name: rocker, mass: 1.5, inertia: [0.00029999999999999997, 0.080150000000000013, 0.080150000000000013, 0, 0, 0], position: [0.20000000000000001, -0.19334072684887946, 0.87268474806997132], orientation: [0.45229639889818712, -0.54353285783265404, 0.45229639889818712, -0.54353285783265404], velocity: [0, -0.062484359907110605, -0.33814031409849227], angular_velocity: [0.85966260551606943, 0, 0]}
joints:
  - {name: A, type: revolute, body_i: ground, body_j: crank, point_i: [0, 0, 0], point_j: [-0.14999999999999999, 0, 0], axis_i: [0, 0, 1], axis_j: [0, 0, 1]}
  - {name: B, type: spherical, body_i: crank, body_j: coupler, point_i: [0.14999999999999999, 0, 0], point_j: [-0.59999999999999998, 0, 0]}
  - {name: C, type: spherical, body_i: coupler, body_j: rocker, point_i: [0.59999999999999998, 0, 0], point_j: [0.40000000000000002, 0, 0]}
  - {name: D, type: revolute, body_i: ground, body_j: rocker, point_i: [0.20000000000000001, 0.20000000000000001, 0.80000000000000004], point_j: [-0.40000000000000002, 0, 0], axis_i: [1, 0, 0], axis_j: [0, 0, 1]}
simulation: {t_end: 5, report_step: 0.01}
