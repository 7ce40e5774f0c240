#!/usr/bin/env python3
"""Issue 14: one forward-dynamics evaluation of a spatial chain, side by side, interleaved, medians.

The chain is validation/simbody_ref's `spatial-chain N [--spherical]` (N rods of 1 kg, 1 m, on
revolute joints with non-parallel axes, each turned 45 deg about the rod from the one before, or on
spherical joints; bent 0.3 rad at every joint). For each N and joint type the script writes the
skymbd model file with `simbody_ref spatial-chain N [--spherical] --model FILE.yaml`, then runs
rounds; in each round, for every chain in turn:

  - every skymbd binary given: `skymbd bench FILE --evals E` (us_per_eval; at the file's state:
    at rest);
  - Simbody: `simbody_ref spatial-chain N [--spherical] --time-forward E` (us_per_realize:
    realize Position..Acceleration of the same chain, velocities set to u = 0.1 (1 + i % 3));
  - MuJoCo: validation/peers' `mujoco_ref` (mj_forward, the same state);
  - DART: validation/peers' `dart_ref` (notify the new state + Skeleton::computeForwardDynamics()).

MuJoCo's and DART's set-up grows like N^3 for a chain (minutes at N = 1024 on spherical joints:
validation/README.md), so each of them runs as one `--serve` process per chain, made once before
the rounds, which times E evaluations whenever asked: the rounds stay interleaved. Above
--mujoco-max-n / --dart-max-n (default 1024) they are left out (their cost: O(N^3) time and O(N^2)
memory). A first round (not reported) sets each column's E so that one measurement takes about
--target seconds. A skymbd binary that fails on a chain (e.g. "does not take spatial models yet")
gets a dash there, and is not asked again.

    /usr/bin/python3 bench/side_by_side_spatial.py [--skymbd label=path ...] [--simbody PATH]
        [--mujoco PATH] [--dart PATH] [--peers simbody,mujoco,dart] [--n 7,64,1024[,10000]]
        [--joints revolute,spherical] [--rounds 5] [--target 0.3]

Prints a Markdown table: the median over the rounds of each column in us per evaluation and ns per
link, and the ratios of every skymbd column to MuJoCo and to Simbody.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))


def first_existing(*paths):
    for p in paths:
        if p and os.path.exists(p):
            return p
    return paths[0]


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def value(out, key):
    m = re.search(key + r"=([0-9.eE+-]+)", out)
    if not m:
        raise RuntimeError("no %s= in output:\n%s" % (key, out))
    return float(m.group(1))


class Server:
    """one `mujoco_ref|dart_ref spatial-chain N [--spherical] --serve` process"""

    def __init__(self, cmd):
        self.cmd = cmd
        t0 = time.time()
        self.p = subprocess.Popen(cmd + ["--serve"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True, bufsize=1)
        line = self.p.stdout.readline()
        if not line.startswith("ready"):
            err = self.p.stderr.read()
            raise RuntimeError("%s: %s%s" % (" ".join(cmd), line, err))
        self.setup_s = value(line, "setup_s")
        self.wall_s = time.time() - t0

    def time(self, evals):
        self.p.stdin.write("%d\n" % evals)
        self.p.stdin.flush()
        line = self.p.stdout.readline()
        if not line:
            raise RuntimeError("%s: ended: %s" % (" ".join(self.cmd), self.p.stderr.read()))
        return value(line, "us_per_eval")

    def close(self):
        try:
            self.p.stdin.close()
        except OSError:
            pass
        self.p.wait()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--skymbd", action="append",
                    help="label=path of a skymbd binary (repeatable; default skymbd=build-me/bin/skymbd of the "
                         "checkout, else build/bin/skymbd, else /work/main/build-me/bin/skymbd)")
    ap.add_argument("--simbody", default=first_existing(os.path.join(ROOT, "validation", "build", "simbody_ref"),
                                                        os.path.join(ROOT, "build-me", "validation", "simbody_ref"),
                                                        os.path.join(ROOT, "build", "validation", "simbody_ref")))
    ap.add_argument("--mujoco", default=os.path.join(ROOT, "validation", "peers", "build", "mujoco_ref"))
    ap.add_argument("--dart", default=os.path.join(ROOT, "validation", "peers", "build", "dart_ref"))
    ap.add_argument("--peers", default="simbody,mujoco,dart", help="which peers to run (comma-separated)")
    ap.add_argument("--n", default="7,64,1024", help="chain lengths (add 10000 for issue 14's largest)")
    ap.add_argument("--joints", default="revolute,spherical")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--target", type=float, default=0.3, help="seconds per measurement (sets E)")
    ap.add_argument("--max-evals", type=int, default=200000)
    ap.add_argument("--mujoco-max-n", type=int, default=1024)
    ap.add_argument("--dart-max-n", type=int, default=1024)
    a = ap.parse_args()

    if not a.skymbd:
        a.skymbd = ["skymbd=" + first_existing(os.path.join(ROOT, "build-me", "bin", "skymbd"),
                                               os.path.join(ROOT, "build", "bin", "skymbd"),
                                               "/work/main/build-me/bin/skymbd")]
    binaries = [s.split("=", 1) for s in a.skymbd]
    peers = [p for p in a.peers.split(",") if p]
    for p in peers:
        if p not in ("simbody", "mujoco", "dart"):
            ap.error("unknown peer " + p)
    if not os.path.exists(a.simbody):
        ap.error("simbody_ref not found (%s): build validation/ (validation/README.md), it writes the models"
                 % a.simbody)
    peer_path = {"simbody": a.simbody, "mujoco": a.mujoco, "dart": a.dart}
    for p in peers:
        if not os.path.exists(peer_path[p]):
            print("note: %s not found (%s): its column is left out" % (p, peer_path[p]), file=sys.stderr)
    peers = [p for p in peers if os.path.exists(peer_path[p])]
    label = {"simbody": "Simbody", "mujoco": "MuJoCo", "dart": "DART"}
    max_n = {"mujoco": a.mujoco_max_n, "dart": a.dart_max_n}

    tmp = tempfile.mkdtemp()
    chains = []  # (name, n, extra args)
    for n in [int(x) for x in a.n.split(",")]:
        for j in a.joints.split(","):
            if j not in ("revolute", "spherical"):
                ap.error("unknown joint type " + j)
            chains.append(("%d %s" % (n, j), n, ["--spherical"] if j == "spherical" else []))

    files = {}
    for name, n, extra in chains:
        files[name] = os.path.join(tmp, name.replace(" ", "_") + ".yaml")
        run([a.simbody, "spatial-chain", str(n)] + extra + ["--model", files[name]])

    def sky_col(lab):
        return lab if lab.startswith("skymbd") else "skymbd " + lab

    sky_path = {sky_col(l): path for l, path in binaries}
    sky = list(sky_path)
    cols = sky + [label[p] for p in peers]
    servers, notes = {}, []
    try:
        for name, n, extra in chains:
            for p in ("mujoco", "dart"):
                if p not in peers:
                    continue
                if n > max_n[p]:
                    notes.append("%s, %s: left out (N > --%s-max-n %d)" % (label[p], name, p, max_n[p]))
                    continue
                print("setting up %s, %s ..." % (label[p], name), file=sys.stderr, flush=True)
                s = Server([peer_path[p], "spatial-chain", str(n)] + extra)
                servers[(name, label[p])] = s
                notes.append("%s, %s: set-up %.3g s" % (label[p], name, s.setup_s))

        failed = {}
        evals = {}

        def measure(name, n, extra, col, e):
            if (name, col) in failed:
                return None
            try:
                if col in sky_path:
                    r = subprocess.run([sky_path[col], "bench", files[name], "--evals", str(e)], capture_output=True, text=True)
                    if r.returncode != 0:
                        raise RuntimeError((r.stderr or r.stdout).strip().splitlines()[-1] if (r.stderr or r.stdout)
                                           else "exit %d" % r.returncode)
                    return value(r.stdout, "us_per_eval")
                if col == "Simbody":
                    return value(run([a.simbody, "spatial-chain", str(n)] + extra + ["--time-forward", str(e)]),
                                 "us_per_realize")
                s = servers.get((name, col))
                return s.time(e) if s else None
            except (RuntimeError, subprocess.CalledProcessError) as ex:
                failed[(name, col)] = str(ex)
                print("%s, %s: failed: %s" % (col, name, ex), file=sys.stderr)
                return None

        # the first round sets E per column and chain; not reported
        for name, n, extra in chains:
            for col in cols:
                us = measure(name, n, extra, col, max(1, 2000 // n))
                if us:
                    evals[(name, col)] = max(1, min(a.max_evals, int(a.target * 1e6 / us)))
        times = {}
        for r in range(a.rounds):
            print("round %d of %d" % (r + 1, a.rounds), file=sys.stderr, flush=True)
            for name, n, extra in chains:
                for col in cols:
                    if (name, col) not in evals:
                        continue
                    us = measure(name, n, extra, col, evals[(name, col)])
                    if us:
                        times.setdefault((name, col), []).append(us)
    finally:
        for s in servers.values():
            s.close()

    med = {k: statistics.median(v) for k, v in times.items()}
    ratio_cols = [(s, ref) for s in sky for ref in ("MuJoCo", "Simbody") if ref in cols]
    head = cols + ["%s / %s" % (s, ref) for s, ref in ratio_cols]
    print("| chain | " + " | ".join(head) + " |")
    print("|---|" + "---|" * len(head))
    for name, n, _ in chains:
        cells = []
        for c in cols:
            v = med.get((name, c))
            cells.append("-" if v is None else "%.3g us (%.0f ns/link)" % (v, 1e3 * v / n))
        for s, ref in ratio_cols:
            x, y = med.get((name, s)), med.get((name, ref))
            cells.append("-" if x is None or y is None else "%.3g" % (x / y))
        print("| %s | %s |" % (name, " | ".join(cells)))
    print("\n(medians of %d interleaved rounds; E per column set for about %g s per measurement)"
          % (a.rounds, a.target))
    for (name, col), msg in sorted(failed.items()):
        notes.append("%s, %s: failed: %s" % (col, name, msg))
    for note in notes:
        print("- " + note)
    return 0


if __name__ == "__main__":
    sys.exit(main())
