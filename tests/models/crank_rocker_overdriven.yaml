# examples/crank_rocker_driven.yaml (a crank-rocker four-bar whose crank is driven: 0 degrees of
# freedom) with a second driver on the rocker's pivot O4: 9 coordinates, 8 joint rows + 2
# driver rows = 10 rows: Gruebler -1. At t = 0 the second driver's angle is the rocker's
# (1.89593948277 rad), so its row is a combination of the others there and it is removed as
# redundant (rank 9, 0 degrees of freedom by rank), but it asks the rocker to stand still while
# the crank drives it: its velocity row does not hold, the run fails at its first report.
# Used by tests/cli/check_test.cpp.
name: crank_rocker_overdriven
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
  - {name: hold, type: joint, joint: O4, position: "1.89593948277"}
simulation:
  t_end: 2                      # two turns
  report_step: 0.01
