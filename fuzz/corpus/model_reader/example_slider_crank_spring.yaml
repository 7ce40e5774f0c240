# skymbd model (schema: docs/model-format.md)
# Slider-crank with a return spring. Units SI (m, kg, s, N, rad).
# Geometry: crank OA pinned to the ground at O = (0, 0), OA = 0.15 m; connecting rod AB = 0.5 m;
# slider B on a translational joint along the ground's x axis (the line y = 0 through O).
# A spring-damper joins the slider to the ground at E = (1.0, 0): stiffness 150 N/m, free length
# 0.2 m, damping 6 N s/m. It is stretched everywhere (|EB| >= 1.0 - 0.65 = 0.35 m), so it pulls
# the slider towards E, that is the crank towards its outer dead centre (theta = 0), while gravity
# pulls the crank down: the equilibrium lies below the x axis, at theta = -0.430 rad (-24.7 deg).
# Initial state: at rest with the crank at theta = 60 deg:
#   A = (0.075, 0.129903810568),  B = (0.557830197896, 0)
# Released, the crank swings down through the dead centre and back, and the damper brings it to
# rest near the equilibrium within the 5 s of the run;
# `skymbd statics` finds the equilibrium directly.
# Uniform rods (J = m L^2 / 12), frame at the midpoint with x from the first named point to the
# second; the slider is a block with its centre on the x axis.
name: slider_crank_spring
gravity: [0, -9.81]
bodies:
  - name: crank                 # OA, L = 0.15 m
    mass: 1
    inertia: 0.001875
    position: [0.0375, 0.0649519052838]
    angle: 1.0471975512         # pi/3
  - name: rod                   # AB, L = 0.5 m
    mass: 2
    inertia: 0.0416666666667
    position: [0.316415098948, 0.0649519052838]
    angle: -0.262822977567
  - name: slider
    mass: 1.5
    inertia: 0.002
    position: [0.557830197896, 0]
joints:
  - {name: O, type: revolute, body_i: ground, point_i: [0, 0], body_j: crank, point_j: [-0.075, 0]}
  - {name: A, type: revolute, body_i: crank, point_i: [0.075, 0], body_j: rod, point_j: [-0.25, 0]}
  - {name: B, type: revolute, body_i: rod, point_i: [0.25, 0], body_j: slider, point_j: [0, 0]}
  - {name: rail, type: translational, body_i: ground, point_i: [0, 0], axis: [1, 0], body_j: slider, point_j: [0, 0]}
forces:
  - name: return_spring
    type: spring_damper
    body_i: ground
    point_i: [1.0, 0]           # E, global (body_i is the ground)
    body_j: slider
    point_j: [0, 0]
    stiffness: 150              # N/m
    free_length: 0.2            # m
    damping: 6                  # N s/m
simulation:
  t_end: 5
  report_step: 0.01
