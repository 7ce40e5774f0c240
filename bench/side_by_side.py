#!/usr/bin/env python3
"""One acceleration analysis (forward-dynamics evaluation) side by side, interleaved, medians.

For each model and each round, runs in turn: every `skymbd bench` binary given (e.g. an old
and a new build), the BM_ChainKernel yardstick of skymbd_bench (chains only), and Simbody's
forward dynamics (`simbody_ref ... --time-forward`), and prints the median over the rounds of
each, in microseconds per evaluation and nanoseconds per link, as a Markdown table.

    python3 bench/side_by_side.py --skymbd new=build/bin/skymbd [--skymbd old=/tmp/old/skymbd] \
        [--bench build/bin/skymbd_bench] [--simbody build/validation/simbody_ref] [--rounds 5] \
        [--models chain7,chain64,chain1024,chain10000,fourbar]

Models: chainN is written by `skymbd gen chain N`; fourbar is examples/fourbar.yaml.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def evals_for(links):
    return max(200, min(200000, 2000000 // max(links, 1)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--skymbd", action="append", required=True, help="label=path of a skymbd binary")
    ap.add_argument("--bench", help="skymbd_bench (for BM_ChainKernel)")
    ap.add_argument("--simbody", help="simbody_ref (for --time-forward)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--models", default="chain7,chain64,chain1024,chain10000,fourbar")
    a = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    binaries = [s.split("=", 1) for s in a.skymbd]
    tmp = tempfile.mkdtemp()
    models = a.models.split(",")
    files, links = {}, {}
    for m in models:
        if m == "fourbar":
            files[m] = os.path.join(here, "..", "examples", "fourbar.yaml")
            links[m] = 3
        else:
            n = int(m[5:])
            files[m] = os.path.join(tmp, m + ".yaml")
            with open(files[m], "w") as f:
                f.write(run([binaries[-1][1], "gen", "chain", str(n)]))
            links[m] = n
    times = {}  # (model, column) -> [us]
    for _ in range(a.rounds):
        for m in models:
            e = evals_for(links[m])
            for label, path in binaries:
                out = run([path, "bench", files[m], "--evals", str(e)])
                us = float(re.search(r"us_per_eval=([0-9.eE+-]+)", out).group(1))
                times.setdefault((m, "skymbd " + label), []).append(us)
            if a.bench and m != "fourbar":
                out = run([a.bench, "--benchmark_filter=BM_ChainKernel/%s$" % m, "--benchmark_min_time=0.2",
                           "--benchmark_format=csv"])
                row = [l for l in out.splitlines() if l.startswith('"BM_ChainKernel')][0].split(",")
                # name, iterations, real_time, cpu_time, time_unit, ...
                times.setdefault((m, "chain kernel"), []).append(float(row[3]))
            if a.simbody:
                args = ["fourbar"] if m == "fourbar" else ["chain", str(links[m])]
                out = run([a.simbody] + args + ["--time-forward", str(e)])
                us = float(re.search(r"us_per_realize=([0-9.eE+-]+)", out).group(1))
                times.setdefault((m, "Simbody"), []).append(us)
    cols = [c for c in dict.fromkeys(c for (_, c) in times)]
    print("| model | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    for m in models:
        cells = []
        for c in cols:
            v = times.get((m, c))
            if not v:
                cells.append("-")
                continue
            med = statistics.median(v)
            cells.append("%.3g us (%.0f ns/link)" % (med, 1e3 * med / links[m]))
        print("| %s | %s |" % (m, " | ".join(cells)))
    print("\n(medians of %d interleaved rounds)" % a.rounds)


if __name__ == "__main__":
    sys.exit(main())
