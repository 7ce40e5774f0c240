bodies:
  - name: rod
    mass: 2            # kg
    inertia: 0.1666667 # kg m^2: 2 * 1^2 / 12
    position: [0, 1]   # m
    angle: 0.3         # rad
    velocity: [1, 4]   # m/s
    angular_velocity: 2  # rad/s
