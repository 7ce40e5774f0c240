# skymbd spatial model (docs/model-format.md), written by validation/simbody_ref:
#   simbody_ref spatial-chain 7 --spherical --t-end 5 --dt 0.01 --model FILE.yaml
# (the same command with -o REF.csv [--accuracy A] writes Simbody's trajectory of exactly this
# mechanism and initial state; validation/README.md)
#
# spatial chain: 7 uniform rods of 1 kg and 1 m (cylinders of radius 0.01 m along body x), rod k joined to
# rod k-1 (rod 1 to the ground at the origin) by a spherical joint Jk at the end of rod k-1 and the start
# of rod k. The chain is bent from the straight line along +x by 0.3 rad at every joint about
# a_k = (0, -sin((k-1) pi/4), cos((k-1) pi/4)) in rod k-1's axes (the axes of the revolute chain's joints),
# each axis turned 45 deg about the rod from the one before. At rest; gravity -y.
dimension: 3
name: spatial_chain7_spherical
gravity: [0, -9.8100000000000005, 0]
bodies:
  - {name: link1, mass: 1, inertia: [5.0000000000000002e-05, 0.083358333333333326, 0.083358333333333326, 0, 0, 0], position: [0.47766824456280293, 0.14776010333066977, 0], orientation: [0.98877107793604235, 0, 0, 0.14943813247359922], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
  - {name: link2, mass: 1, inertia: [5.0000000000000002e-05, 0.083358333333333326, 0.083358333333333326, 0, 0, 0], position: [1.3807938000707392, 0.5364964554809919, 0.10448217105394156], orientation: [0.96187730885736156, 0.015790935705441544, -0.10448217105394157, 0.25224227438461133], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
  - {name: link3, mass: 1, inertia: [5.0000000000000002e-05, 0.083358333333333326, 0.083358333333333326, 0, 0, 0], position: [2.1841836095650833, 0.99540908632432201, 0.4532403334184909], orientation: [0.93546284300202465, 0.053308234934017693, -0.24705009760247926, 0.24705009760247926], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
  - {name: link4, mass: 1, inertia: [5.0000000000000002e-05, 0.083358333333333326, 0.083358333333333326, 0, 0, 0], position: [2.9286728535307871, 1.3072390962362195, 1.0243498282621002], orientation: [0.92495860364422644, 0.10492057453624612, -0.33749213679959045, 0.13979382025666626], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
  - {name: link5, mass: 1, inertia: [5.0000000000000002e-05, 0.083358333333333326, 0.083358333333333326, 0, 0, 0], position: [3.6940907610435856, 1.3521009608049335, 1.648682339452211], orientation: [0.93546284300202465, 0.15417662422972825, -0.3180233291815156, -2.9670420181049194e-17], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
  - {name: link6, mass: 1, inertia: [5.0000000000000002e-05, 0.083358333333333326, 0.083358333333333326, 0, 0, 0], position: [4.5464111199628006, 1.1868505627388408, 2.1218742204831744], orientation: [0.95856372076400165, 0.1860505040519437, -0.19931146568308558, -0.082557512222393797], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
  - {name: link7, mass: 1, inertia: [5.0000000000000002e-05, 0.083358333333333326, 0.083358333333333326, 0, 0, 0], position: [5.4940755300883328, 1.0074447883643058, 2.3396217312962762], orientation: [0.97758481666246155, 0.19629859789016527, -0.053827440480559971, -0.053827440480560027], velocity: [0, 0, 0], angular_velocity: [0, 0, 0]}
joints:
  - {name: J1, type: spherical, body_i: ground, body_j: link1, point_i: [0, 0, 0], point_j: [-0.5, 0, 0]}
  - {name: J2, type: spherical, body_i: link1, body_j: link2, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0]}
  - {name: J3, type: spherical, body_i: link2, body_j: link3, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0]}
  - {name: J4, type: spherical, body_i: link3, body_j: link4, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0]}
  - {name: J5, type: spherical, body_i: link4, body_j: link5, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0]}
  - {name: J6, type: spherical, body_i: link5, body_j: link6, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0]}
  - {name: J7, type: spherical, body_i: link6, body_j: link7, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0]}
simulation: {t_end: 5, report_step: 0.01}
