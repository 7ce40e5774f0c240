#!/usr/bin/env python3
"""An HDF5 result of `skymbd run` read by h5py (Debian's python3-h5py), as a user's script would:
the datasets t, q, qd, qdd, lambda, extra with their shapes, the attributes columns and units,
the file's model, bodies and status, and every value equal to the CSV of the same run (the
CSV's %.17g read by float() gives the very double); chunked and compressed. And the table of
`skymbd sweep -o table.h5` with a failing run: its datasets' shapes and types, the columns, every
value equal to the CSV table's (NaN for an empty cell), the error strings and the ok flags.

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


SWEEP_STUDY = """model: {model}
design: list
parameters:
  - {{path: bodies.crank.mass}}
  - {{path: simulation.t_end}}
runs:
  - [1, 0.2]
  - [-1, 0.2]
  - [2, 0.3]
outputs:
  - {{column: crank.phi, at: [0.1]}}
  - {{column: crank.w, max: true}}
  - final: [crank.phi]
simulation: {{report_step: 0.01}}
"""


def check_sweep(a):
    study = os.path.join(a.work, "study.yaml")
    with open(study, "w") as f:
        f.write(SWEEP_STUDY.format(model=os.path.abspath(os.path.join(a.source, "examples", "fourbar.yaml"))))
    out_csv, out_h5 = os.path.join(a.work, "table.csv"), os.path.join(a.work, "table.h5")
    for out in (out_csv, out_h5):
        code = subprocess.run([a.cli, "sweep", study, "-q", "-o", out], capture_output=True).returncode
        check(code == 3, "sweep -o %s: exit %d, not 3 (one run fails)" % (out, code))
    if failures:
        return
    with open(out_csv, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    params, outs = header[1:3], header[3:7]
    with h5py.File(out_h5, "r") as f:
        check([str(c) for c in f.attrs["columns"]] == header, "the table's columns: the CSV header")
        check(f.attrs["study"] == study and f.attrs["design"] == "list", "study and design")
        check(f["run"].shape == (3,) and f["run"].dtype == "int64", "run: 3 int64")
        check(f["parameters"].shape == (3, 2) and f["outputs"].shape == (3, 4), "parameters 3 x 2, outputs 3 x 4")
        check([str(c) for c in f["parameters"].attrs["columns"]] == params, "parameters' columns")
        check([str(c) for c in f["outputs"].attrs["columns"]] == outs, "outputs' columns")
        check(f["ok"].dtype == "uint8" and list(f["ok"][()]) == [1, 0, 1], "ok: 1 0 1")
        check("wall_s" not in f, "no wall_s without --timing")
        errors = list(f["error"].asstr()[()])
        check(errors[0] == "" and errors[2] == "" and "mass" in errors[1], "error: %r" % errors)
        for r, row in enumerate(data):
            check(int(f["run"][r]) == int(row[0]) and int(f["steps"][r]) == int(row[7]), "run %d: run and steps" % r)
            check(errors[r] == row[9], "run %d: the error as the CSV's" % r)
            for name, first, cols in (("parameters", 1, params), ("outputs", 3, outs)):
                for c in range(len(cols)):
                    v, cell = float(f[name][r, c]), row[first + c]
                    if cell == "":
                        check(math.isnan(v), "%s %s run %d: NaN for an empty cell" % (name, cols[c], r))
                    else:
                        check(v == float(cell), "%s %s run %d: %r vs %s" % (name, cols[c], r, v, cell))
        check(float(f["outputs"][2, 3]) == float(data[2][6]), "final(crank.phi) of run 2")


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
    check_sweep(a)
    print("%d failures" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
