#!/usr/bin/env python3
"""MuJoCo and DART against Simbody on the spatial chain, at the state that is timed.

Runs `simbody_ref spatial-chain N [--spherical] --time-forward 1 --dump`, and the same with
mujoco_ref and dart_ref (validation/peers), and compares with Simbody's, body by body in global
axes: the state, which each program sets in its own joint coordinates (r the centre of mass,
e the body x axis = the rod's direction, w the angular velocity, v the centre-of-mass velocity),
and the result (the angular acceleration split into alpha_perp, across the rod, and alpha_spin =
alpha . e, about it; a the centre-of-mass acceleration). Prints, per peer and chain, the largest
absolute difference of each quantity over all bodies and components and, in parentheses, the
largest magnitude of Simbody's (its scale); exits 1 when a difference exceeds --tol x (1 + scale).
alpha_spin may also pass within --tol-spin (absolute): on spherical joints a rod's spin about its
own axis is decoupled and its inertia is Ixx = 5e-5 kg m^2, so its acceleration (physically 0
here) is round-off amplified by 1/Ixx in every program. The default --n 7 is the check of
validation/README.md; at larger N MuJoCo's round-off grows (its dense mass-matrix factorization)
and the spherical chains exceed --tol from N = 64 on, while DART and Simbody agree to about 1e-12.

    /usr/bin/python3 validation/peer_check.py [--simbody validation/build/simbody_ref]
        [--mujoco validation/peers/build/mujoco_ref] [--dart validation/peers/build/dart_ref]
        [--n 7] [--tol 1e-9] [--tol-spin 1e-6]
"""
import argparse
import os
import subprocess
import sys
import tempfile


def dump(cmd, path):
    subprocess.run(cmd + ["--dump", path], check=True, capture_output=True, text=True)
    rows = {}
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            p = line.split()
            rows[p[0]] = [float(x) for x in p[1:]]
    return rows


def vec(row, c):
    return row[c:c + 3]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def quantities(row, e):
    """the compared quantities of one body's dump row; e: the body's x axis (Simbody's)"""
    al = vec(row, 6)
    spin = dot(al, e)
    return {"r": vec(row, 12), "e": vec(row, 15), "w": vec(row, 0), "v": vec(row, 3),
            "alpha_perp": [al[i] - spin * e[i] for i in range(3)], "alpha_spin": [spin], "a": vec(row, 9)}


QUANT = ["r", "e", "w", "v", "alpha_perp", "alpha_spin", "a"]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser()
    ap.add_argument("--simbody", default=os.path.join(here, "build", "simbody_ref"))
    ap.add_argument("--mujoco", default=os.path.join(here, "peers", "build", "mujoco_ref"))
    ap.add_argument("--dart", default=os.path.join(here, "peers", "build", "dart_ref"))
    ap.add_argument("--n", default="7", help="chain lengths, comma-separated")
    ap.add_argument("--tol", type=float, default=1e-9)
    ap.add_argument("--tol-spin", type=float, default=1e-6,
                    help="absolute tolerance of alpha_spin (round-off / Ixx: see the docstring)")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp()
    peers = [(name, path) for name, path in (("MuJoCo", a.mujoco), ("DART", a.dart)) if os.path.exists(path)]
    ok = True
    print("| chain | peer | " + " | ".join(q for q in QUANT) + " |")
    print("|---|---|" + "---|" * len(QUANT))
    for n in [int(x) for x in a.n.split(",")]:
        for sph in (False, True):
            extra = ["--spherical"] if sph else []
            label = "%d %s" % (n, "spherical" if sph else "revolute")
            ref = dump([a.simbody, "spatial-chain", str(n)] + extra + ["--time-forward", "1"],
                       os.path.join(tmp, "simbody.txt"))
            for name, path in peers:
                got = dump([path, "spatial-chain", str(n)] + extra + ["--evals", "1"],
                           os.path.join(tmp, name + ".txt"))
                if set(got) != set(ref):
                    print("%s: %s has bodies %d, Simbody %d" % (label, name, len(got), len(ref)))
                    ok = False
                    continue
                cells = []
                for q in QUANT:
                    diff = scale = 0.0
                    for b in ref:
                        e = vec(ref[b], 15)
                        x, y = quantities(got[b], e)[q], quantities(ref[b], e)[q]
                        diff = max(diff, max(abs(u - w) for u, w in zip(x, y)))
                        scale = max(scale, max(abs(w) for w in y))
                    cells.append("%.1e (%.3g)" % (diff, scale))
                    if diff > a.tol * (1 + scale) and not (q == "alpha_spin" and diff <= a.tol_spin):
                        ok = False
                print("| %s | %s | %s |" % (label, name, " | ".join(cells)))
    if not peers:
        print("no peer programs found (build validation/peers)")
        return 1
    print("\nall within %g x (1 + scale)" % a.tol if ok else "\nFAILED: a difference exceeds %g x (1 + scale)" % a.tol)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
