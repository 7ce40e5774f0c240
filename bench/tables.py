#!/usr/bin/env python3
"""Markdown tables of docs/performance.md from skymbd_bench JSON output.

    skymbd_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
                 --benchmark_out=bench.json --benchmark_out_format=json
    python3 bench/tables.py bench.json [more.json ...]

Uses the median aggregate of every benchmark; with several files, a benchmark in a later file
replaces the same benchmark in an earlier one. Times are CPU time (the thread's own run time) and
wall time ("real_time"), both medians; ratios and per-link costs use CPU time, except in the
partitioned-solver tables (BM_Partitioned*), which use wall time: parallel speed-up is about wall
time, and those benchmarks measure the CPU time of the whole process (all threads).
"""
import json
import re
import sys

UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


REPS = {}  # benchmark name -> wall times (s) of its single repetitions, when the JSON has them


def load(paths):
    runs = {}
    for p in paths:
        with open(p) as f:
            for b in json.load(f)["benchmarks"]:
                if b.get("run_type") == "iteration" and "real_time" in b:
                    name = re.sub(r"/iterations:\d+", "", b["run_name"])
                    REPS.setdefault(name, []).append(b["real_time"] * UNIT[b["time_unit"]])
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


def partitioned_table(runs):
    """BM_Partitioned/<K>/<threads>/<N> and BM_PartitionedRef/proposed/<threads>/<N>: wall time
    (real_time; these benchmarks use UseRealTime + MeasureProcessCPUTime), medians."""
    t = {}  # (K or "P", threads, N) -> run; "P" = proposed
    for name, b in runs.items():
        name = name.replace("/process_time", "").replace("/real_time", "")
        m = re.fullmatch(r"BM_Partitioned/(\d+)/(\d+)/(\d+)", name)
        if m:
            t[(int(m.group(1)), int(m.group(2)), int(m.group(3)))] = b
        m = re.fullmatch(r"BM_PartitionedRef/proposed/(\d+)/(\d+)", name)
        if m:
            t[("P", int(m.group(1)), int(m.group(2)))] = b
    if not t:
        return
    ns = sorted({k[2] for k in t})
    ks = sorted({k[0] for k in t if k[0] != "P"})
    cols = [("P", 1), ("P", 2)] + [(k, th) for k in ks for th in (1, 2)]

    def head(c):
        return f"proposed {c[1]}t" if c[0] == "P" else f"K={c[0]} {c[1]}t"

    def w(key):
        return t[key]["wall_s"] if key in t else None

    print("\nPartitioned solver, one acceleration analysis: median wall time (real_time); "
          "proposed 2t = proposed with System::setThreads(2)\n")
    print("| N | " + " | ".join(head(c) for c in cols) + " |")
    print("|---:|" + "---:|" * len(cols))
    for n in ns:
        print(f"| {n} | " + " | ".join(fmt_t(w((c[0], c[1], n))) if w((c[0], c[1], n)) else "-" for c in cols) + " |")

    def best(key):
        if key not in t:
            return None
        reps = REPS.get(t[key]["run_name"])
        return min(reps) if reps else None

    if any(best((c[0], c[1], n)) for c in cols for n in ns):
        print("\nFastest repetition (wall; the JSON holds every repetition): what the machine gives when "
              "no other process takes the second core\n")
        print("| N | " + " | ".join(head(c) for c in cols) + " |")
        print("|---:|" + "---:|" * len(cols))
        for n in ns:
            print(f"| {n} | " + " | ".join(fmt_t(best((c[0], c[1], n))) if best((c[0], c[1], n)) else "-"
                                          for c in cols) + " |")
        print("\nSpeed-up 2 threads over 1 thread from the fastest repetitions\n")
        print("| N | proposed | " + " | ".join(f"K={k}" for k in ks) + " |")
        print("|---:|" + "---:|" * (len(ks) + 1))
        for n in ns:
            cells = []
            for k in ["P"] + ks:
                a, b = best((k, 1, n)), best((k, 2, n))
                cells.append(f"{a / b:.2f}" if a and b else "-")
            print(f"| {n} | " + " | ".join(cells) + " |")

    print("\nSpeed-up of 2 threads over 1 thread, same partition (wall): T(K, 1t) / T(K, 2t); "
          "proposed: evaluation threads only\n")
    print("| N | proposed | " + " | ".join(f"K={k}" for k in ks) + " |")
    print("|---:|" + "---:|" * (len(ks) + 1))
    for n in ns:
        cells = []
        for k in ["P"] + ks:
            a, b = w((k, 1, n)), w((k, 2, n))
            cells.append(f"{a / b:.2f}" if a and b else "-")
        print(f"| {n} | " + " | ".join(cells) + " |")

    print("\nProposed (1 thread) / partitioned (wall): > 1 means the partitioned solver is faster\n")
    print("| N | " + " | ".join(f"K={k} {th}t" for k in ks for th in (1, 2)) + " | proposed 1t / proposed 2t |")
    print("|---:|" + "---:|" * (2 * len(ks) + 1))
    for n in ns:
        p1 = w(("P", 1, n))
        cells = [f"{p1 / w((k, th, n)):.2f}" if p1 and w((k, th, n)) else "-" for k in ks for th in (1, 2)]
        p2 = w(("P", 2, n))
        cells.append(f"{p1 / p2:.2f}" if p1 and p2 else "-")
        print(f"| {n} | " + " | ".join(cells) + " |")

    print("\nProcess CPU time / wall time (cores kept busy, spinning OpenMP workers included)\n")
    print("| N | " + " | ".join(head(c) for c in cols) + " |")
    print("|---:|" + "---:|" * len(cols))
    for n in ns:
        cells = []
        for c in cols:
            b = t.get((c[0], c[1], n))
            cells.append(f"{b['cpu_s'] / b['wall_s']:.2f}" if b else "-")
        print(f"| {n} | " + " | ".join(cells) + " |")

    print("\nSet-up checks: max over K of err_qdd (partitioned vs proposed, relative), its tolerance, "
          "max residual of Phi_q qdd = gamma (relative)\n")
    print("| N | max err_qdd | tol | max err_lambda | max res (partitioned) | res (proposed) | S size at K = " +
          ", ".join(str(k) for k in ks) + " |")
    print("|---:|---:|---:|---:|---:|---:|---|")
    for n in ns:
        bs = [t[(k, th, n)] for k in ks for th in (1, 2) if (k, th, n) in t]
        p = t.get(("P", 1, n))
        sizes = ", ".join(str(int(t[(k, 1, n)]["S"])) for k in ks if (k, 1, n) in t)
        print(f"| {n} | {max(b['err_qdd'] for b in bs):.2e} | {bs[0]['tol']:.2e} | "
              f"{max(b['err_lambda'] for b in bs):.2e} | {max(b['res'] for b in bs):.2e} | "
              f"{p['res']:.2e} | {sizes} |" if p else f"| {n} | - |")
        if any(b["dbits_1t"] != 0 for b in bs):
            print(f"(N = {n}: 2-thread qdd differs from 1-thread qdd)")


def phase_table(runs):
    """BM_PhaseSplit/<K or proposed>/<threads>/<N>: wall time per phase (counters), medians."""
    rows = []
    for name, b in runs.items():
        m = re.fullmatch(r"BM_PhaseSplit/(\w+)/(\d+)/(\d+)/process_time/real_time", name)
        if m:
            rows.append((int(m.group(3)), m.group(1), int(m.group(2)), b))
    if not rows:
        return
    rows.sort(key=lambda r: (r[0], r[1] != "proposed", r[1], r[2]))
    print("\nOne acceleration analysis split into its phases: median wall time per phase (us)\n")
    print("| N | solver | threads | evaluate | factorize | solve | total |")
    print("|---:|---|---:|---:|---:|---:|---:|")
    for n, k, th, b in rows:
        solver = "proposed" if k == "proposed" else f"partitioned K={k}"
        e, f, s_ = b["evaluate_us"], b["factorize_us"], b["solve_us"]
        print(f"| {n} | {solver} | {th} | {e:.0f} | {f:.0f} | {s_:.0f} | {e + f + s_:.0f} |")


def main():
    runs = load(sys.argv[1:])
    if any(k.startswith("BM_Acceleration") or k.startswith("BM_Rkf45Step") for k in runs):
        scaling_table(runs, "BM_Acceleration", "Acceleration analysis")
        scaling_table(runs, "BM_Rkf45Step", "One RKF45 step")
    linalg_table(runs)
    sloan_table(runs)
    partitioned_table(runs)
    phase_table(runs)


if __name__ == "__main__":
    main()
