#!/usr/bin/env python3
"""Markdown tables of docs/performance.md from skymbd_bench JSON output.

    skymbd_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
                 --benchmark_out=bench.json --benchmark_out_format=json
    python3 bench/tables.py bench.json [more.json ...]

Uses the median aggregate of every benchmark; with several files, a benchmark in a later file
replaces the same benchmark in an earlier one. Times are CPU time (the thread's own run time) and
wall time ("real_time"), both medians; ratios and per-link costs use CPU time.
"""
import json
import re
import sys

UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def load(paths):
    runs = {}
    for p in paths:
        with open(p) as f:
            for b in json.load(f)["benchmarks"]:
                if b.get("aggregate_name") != "median":
                    continue
                name = re.sub(r"/iterations:\d+", "", b["run_name"])
                s = UNIT[b["time_unit"]]
                b["cpu_s"] = b["cpu_time"] * s
                b["wall_s"] = b["real_time"] * s
                b["iters"] = re.search(r"/iterations:(\d+)", b["run_name"])
                runs[name] = b
    return runs


def fmt_t(s):
    for unit, f in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if s >= f:
            return f"{s / f:.3g} {unit}"
    return f"{s / 1e-9:.3g} ns"


def chain_ns(runs, family, solver):
    ns = []
    for k in runs:
        m = re.fullmatch(rf"{family}/{solver}/chain(\d+)", k)
        if m:
            ns.append(int(m.group(1)))
    return sorted(ns)


def scaling_table(runs, family, what):
    ns = sorted(set(chain_ns(runs, family, "proposed")) | set(chain_ns(runs, family, "conventional")))
    print(f"\n{what}: median CPU time (wall time in brackets), ratio = conventional / proposed (CPU)\n")
    print("| model | links | proposed | conventional | ratio | proposed per link |")
    print("|---|---:|---:|---:|---:|---:|")
    rows = [(f"chain{n}", n) for n in ns] + [("fourbar", 3)]
    for model, links in rows:
        p = runs.get(f"{family}/proposed/{model}")
        c = runs.get(f"{family}/conventional/{model}")
        ps = f"{fmt_t(p['cpu_s'])} ({fmt_t(p['wall_s'])})" if p else "-"
        cs = f"{fmt_t(c['cpu_s'])} ({fmt_t(c['wall_s'])})" if c else "-"
        if c and c["iters"]:
            cs += f" [{c['iters'].group(1)} it.]"
        ratio = f"{c['cpu_s'] / p['cpu_s']:.3g}" if p and c else "-"
        per = fmt_t(p["cpu_s"] / links) if p else "-"
        print(f"| {model} | {links} | {ps} | {cs} | {ratio} | {per} |")
    # flatness of the per-link cost, N >= 64
    per = {n: runs[f"{family}/proposed/chain{n}"]["cpu_s"] / n for n in chain_ns(runs, family, "proposed") if n >= 64}
    if per:
        lo, hi = min(per.values()), max(per.values())
        base = per[min(per)]
        print(f"\nproposed per link, N = {min(per)}..{max(per)}: min {fmt_t(lo)}, max {fmt_t(hi)}, "
              f"max/min = {hi / lo:.3f}; N = {max(per)} vs N = {min(per)}: {per[max(per)] / base:.3f}")


def linalg_table(runs):
    models = []
    for k in runs:
        m = re.fullmatch(r"BM_FactorSolve/skyline/(\w+)", k)
        if m:
            models.append(m.group(1))
    order = {"chain7": 0, "chain512": 1, "chain4096": 2, "ladder": 3}
    models.sort(key=lambda m: order.get(m, 9))
    print("\nFactorise + solve of C: median CPU time (wall in brackets); skyline includes the value copy\n")
    print("| matrix | n | profile | pattern nnz | skyline | copy only | SimplicialLDLT | CHOLMOD | faster lib / skyline |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for m in models:
        s = runs[f"BM_FactorSolve/skyline/{m}"]
        e = runs[f"BM_FactorSolve/eigen_ldlt/{m}"]
        c = runs[f"BM_FactorSolve/cholmod/{m}"]
        cp = runs[f"BM_FactorSolve/copy_only/{m}"]
        best = min(e["cpu_s"], c["cpu_s"])
        print(f"| {m} | {int(s['n'])} | {int(s['profile'])} | {int(s['pattern_nnz'])} | "
              f"{fmt_t(s['cpu_s'])} ({fmt_t(s['wall_s'])}) | {fmt_t(cp['cpu_s'])} | "
              f"{fmt_t(e['cpu_s'])} ({fmt_t(e['wall_s'])}) | {fmt_t(c['cpu_s'])} ({fmt_t(c['wall_s'])}) | "
              f"{best / s['cpu_s']:.2f} |")


def sloan_table(runs):
    print("\nSloan ordering of the joint graph: median CPU time (wall in brackets) and profile of C\n")
    print("| graph | nodes | ours | Boost | Boost / ours | profile ours | profile Boost | node profile ours | node profile Boost |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for m in ("chain10000", "ladder"):
        o = runs.get(f"BM_Sloan/ours/{m}")
        b = runs.get(f"BM_Sloan/boost/{m}")
        if not o or not b:
            continue
        print(f"| {m} | {int(o['nodes'])} | {fmt_t(o['cpu_s'])} ({fmt_t(o['wall_s'])}) | "
              f"{fmt_t(b['cpu_s'])} ({fmt_t(b['wall_s'])}) | {b['cpu_s'] / o['cpu_s']:.2f} | "
              f"{int(o['profile'])} | {int(b['profile'])} | {int(o['node_profile'])} | {int(b['node_profile'])} |")


def main():
    runs = load(sys.argv[1:])
    scaling_table(runs, "BM_Acceleration", "Acceleration analysis")
    scaling_table(runs, "BM_Rkf45Step", "One RKF45 step")
    linalg_table(runs)
    sloan_table(runs)


if __name__ == "__main__":
    main()
