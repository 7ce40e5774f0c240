#!/usr/bin/env python3
"""The cost of calling skymbd from Python, side by side in one process (docs/performance.md,
"Python overhead"):

- one acceleration analysis of chain7 (and the four-bar, chain64) from Python, with new result
  arrays and with arrays given to fill, against the same analysis in a C++ loop
  (Analysis._time_acceleration): the difference is what Python adds to a call;
- skymbd.simulate of chain7 (paper settings, 5 s) against `skymbd run` of the same file, the
  run's own wall time (the integration, as the CLI's summary line reports it) and the whole
  call or process.

Usage: PYTHONPATH=build/python python3 bench/python_overhead.py build/bin/skymbd [repeats]
Medians over the repeats, the C++ and Python timings interleaved.
"""
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import skymbd

cli = sys.argv[1]
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 7
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def per_call(f, n):
    t0 = time.perf_counter()
    for _ in range(n):
        f()
    return (time.perf_counter() - t0) / n


print("acceleration analysis, us per call (median of %d)" % repeats)
print("model    C++ loop  Python(new arrays)  Python(out=)  overhead(new)  overhead(out=)")
for name, model in [("chain7", skymbd.load(os.path.join(root, "examples", "chain7.yaml"))),
                    ("fourbar", skymbd.fourbar()), ("chain64", skymbd.chain(64))]:
    a = skymbd.Analysis(model)
    q, qd = a.initial_state()
    q = a.position(q)
    qd = a.velocity(q, qd)
    qdd, lam = a.acceleration(q, qd)
    n = 20000 if a.nq < 100 else 2000
    c, p_new, p_out = [], [], []
    for _ in range(repeats):
        c.append(a._time_acceleration(q, qd, 0.0, n))
        p_new.append(per_call(lambda: a.acceleration(q, qd), n))
        p_out.append(per_call(lambda: a.acceleration(q, qd, 0.0, qdd, lam), n))
    mc, mn, mo = (1e6 * statistics.median(x) for x in (c, p_new, p_out))
    print(f"{name:8s} {mc:8.3f}  {mn:18.3f}  {mo:12.3f}  {mn - mc:13.3f}  {mo - mc:14.3f}")

print("\nchain7, 5 s at the paper's settings: simulate against skymbd run (median of %d)" % repeats)
path = os.path.join(root, "examples", "chain7.yaml")
py_run, py_call, cli_run, cli_proc = [], [], [], []
with tempfile.TemporaryDirectory() as d:
    out = os.path.join(d, "out.csv")
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = skymbd.simulate(path)
        py_call.append(time.perf_counter() - t0)
        py_run.append(r.info["wall_seconds"])
        t0 = time.perf_counter()
        p = subprocess.run([cli, "run", path, "-o", out], capture_output=True, text=True, check=True)
        cli_proc.append(time.perf_counter() - t0)
        cli_run.append(float(re.search(r"wall ([0-9.e+-]+) s", p.stdout).group(1)))
m = [1e3 * statistics.median(x) for x in (py_run, cli_run, py_call, cli_proc)]
print(f"the run (wall_seconds):    Python {m[0]:.3f} ms, CLI {m[1]:.3f} ms, ratio {m[0] / m[1]:.3f}")
print(f"the call / the process:    Python {m[2]:.3f} ms, CLI {m[3]:.3f} ms (reading the file, writing the CSV, starting the process)")
