"""A pendulum built as a dict, run by skymbd from Python: its period against the closed form,
then the same rod held upright by a PD controller in a step-by-step loop (docs/api.md)."""
import math

import numpy as np

import skymbd

L, m, g, swing = 1.0, 2.0, 9.81, 0.05  # [m], [kg], [m/s^2], [rad] from hanging
angle = -math.pi / 2 + swing  # along the rod, from the pin to its free end
model = skymbd.from_dict({
    "name": "pendulum",
    "gravity": [0.0, -g],
    "bodies": [{"name": "rod", "mass": m, "inertia": m * L * L / 12,
                "position": [0.5 * L * math.cos(angle), 0.5 * L * math.sin(angle)], "angle": angle}],
    "joints": [{"name": "pin", "type": "revolute", "body_i": "ground", "body_j": "rod",
                "point_i": [0.0, 0.0], "point_j": [-0.5 * L, 0.0]}],
})

# a whole run: the rows of `skymbd run`, as a numpy array
result = skymbd.simulate(model, t_end=10.0, report_step=1e-3, integrator="dopri5", error_norm="rms", rtol=1e-10)
t, a = result.t, result["rod.phi"] + math.pi / 2
up = np.nonzero((a[:-1] < 0) & (a[1:] >= 0))[0]  # crossings of the middle going up
tc = t[up] - a[up] * (t[up + 1] - t[up]) / (a[up + 1] - a[up])
period = (tc[-1] - tc[0]) / (len(tc) - 1)
exact = 2 * math.pi * math.sqrt(2 * L / (3 * g)) * (1 + swing ** 2 / 16)
print(f"period {period:.9f} s (theory {exact:.9f} s), {len(tc) - 1} swings")
assert abs(period - exact) < 1e-5 * exact

# a control loop: from hanging still, a PD torque at the pin swings the rod up and holds it
sim = skymbd.Simulation(model, step=1e-3, integrator="rk4")
target, kp, kd = math.pi / 2, 200.0, 30.0  # upright
while sim.t < 5.0:
    phi, w = sim.q[2], sim.qd[2]
    sim.apply("rod", torque=-kp * (phi - target) - kd * w)  # the pin's motor (its reaction on the ground left out)
    sim.step()
print(f"after {sim.t:.3f} s the rod is at {math.degrees(sim.q[2]):.4f} deg (target {math.degrees(target):.1f})")
assert abs(sim.q[2] - target) < 0.05
