#!/usr/bin/env python3
"""An HDF5 result of `skymbd run` read by h5py (Debian's python3-h5py), as a user's script would:
the datasets t, q, qd, qdd, lambda, extra with their shapes, the attributes columns and units,
the file's model, bodies and status, and every value equal to the CSV of the same run (the
CSV's %.17g read by float() gives the very double); chunked and compressed.

Exit 0 passed, 1 failed, 77 skipped (no h5py: ctest reports it as skipped).
Usage: h5py_test.py --cli build/bin/skymbd --source . --work DIR
"""
import argparse
import csv
import math
import os
import shutil
import subprocess
import sys

try:
    import h5py
except ImportError:
    print("skipped: h5py is not installed (Debian python3-h5py)")
    sys.exit(77)

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL: " + what)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    model = os.path.join(a.source, "examples", "slider_crank_spring.yaml")
    out_csv, out_h5 = os.path.join(a.work, "r.csv"), os.path.join(a.work, "r.h5")
    for out in (out_csv, out_h5):
        subprocess.run([a.cli, "run", model, "-q", "--t-end", "1", "--reactions", "--energy", "-o", out], check=True)
    with open(out_csv, newline="") as f:
        rows = list(csv.reader(f))
    names, data = rows[0], rows[1:]
    col = {n: k for k, n in enumerate(names)}
    with h5py.File(out_h5, "r") as f:
        for name in ("t", "q", "qd", "qdd", "lambda", "extra"):
            check(name in f, "dataset %s" % name)
        n = f["t"].shape[0]
        check(n == len(data), "rows: %d in HDF5, %d in the CSV" % (n, len(data)))
        check(f["t"].attrs["units"] == "s", "t's units")
        check(f.attrs["status"] == "complete", "status " + str(f.attrs["status"]))
        check(f.attrs["model_file"] == model, "model_file")
        bodies = list(f.attrs["bodies"])
        check(len(bodies) * 3 == f["q"].shape[1], "bodies and q's columns")
        for name in ("q", "qd", "qdd", "extra"):
            d = f[name]
            cols = [str(c) for c in d.attrs["columns"]]
            units = [str(u) for u in d.attrs["units"]]
            check(len(cols) == d.shape[1] and len(units) == d.shape[1], "%s: columns and units" % name)
            check(d.chunks is not None and d.compression == "gzip" and d.shuffle, "%s: chunked, shuffled, deflated" % name)
            check(d.maxshape[0] is None, "%s: extendible" % name)
            values = d[()]
            for c, cname in enumerate(cols):
                if cname not in col:
                    check(False, "%s: column %s not in the CSV" % (name, cname))
                    continue
                for r in range(n):
                    cell = data[r][col[cname]]
                    v = float(values[r, c])
                    if cell == "":
                        check(math.isnan(v), "%s %s row %d: NaN for an empty cell" % (name, cname, r))
                    elif float(cell) != v:
                        check(False, "%s %s row %d: %r vs %s" % (name, cname, r, v, cell))
                        break
        check(f["q"].attrs["columns"][0] == bodies[0] + ".x", "q's first column")
        check(f["qdd"].attrs["units"][2] == "rad/s^2", "qdd's units")
        t = f["t"][()]
        check(all(float(t[r]) == float(data[r][0]) for r in range(n)), "t")
        check(f["lambda"].shape[0] == n and len(f["lambda"].attrs["columns"]) == f["lambda"].shape[1], "lambda")
    print("%d failures" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
