#!/usr/bin/env python3
"""skymbd against Simbody at equal error: chainN from rest, t = 0 ... 1 s.

For each tolerance 1e-3 ... 10^-(kmax-1), runs `skymbd run` (proposed solver, RKF45 tol = tol,
NR tol = min(tol, 1e-3)) and validation's `simbody_ref` (RungeKuttaMerson, accuracy = tol),
and prints each program's simulation wall time (its own clock: skymbd's "wall", Simbody's
"wall_s"; median of `reps` runs), accepted steps, and error at t = 1 s: the largest absolute
difference over every x, y, phi, vx, vy, w from Simbody at accuracy 1e-12 (skymbd at 1e-12 is
printed against it too, the floor of the comparison).

Needs build/bin/skymbd and build/validation/simbody_ref (`make paper`, or
`cmake -S validation -B build/validation && cmake --build build/validation`).
Usage: bench/work_precision_simbody.py N [reps=3] [kmax=10] [build=build]
"""
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def last_row(path):
    lines = [l for l in Path(path).read_text().splitlines() if l.strip()]
    return dict(zip(lines[0].split(','), map(float, lines[-1].split(','))))


def error(path, ref):
    a, r = last_row(path), last_row(ref)
    return max(abs(a[c] - r[c]) for c in r if re.search(r'\.(x|y|phi|vx|vy|w)$', c))


def main():
    n = int(sys.argv[1])
    reps = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    kmax = int(sys.argv[3]) if len(sys.argv) > 3 else 10
    build = Path(sys.argv[4] if len(sys.argv) > 4 else 'build')
    sky, sim = build / 'bin' / 'skymbd', build / 'validation' / 'simbody_ref'
    work = Path(tempfile.mkdtemp(prefix='wp-simbody-'))
    model = work / ('chain%d.yaml' % n)
    with open(model, 'w') as f:
        subprocess.run([str(sky), 'gen', 'chain', str(n)], stdout=f, check=True)

    def run_sky(tol, out):
        o = subprocess.run([str(sky), 'run', str(model), '-o', str(out), '--t-end', '1', '--report-step', '1',
                            '--tol', repr(tol), '--nr-tol', repr(min(tol, 1e-3))],
                           capture_output=True, text=True, check=True).stdout
        return float(re.search(r'wall ([0-9.e+-]+) s', o).group(1)), int(re.search(r'steps (\d+) accepted', o).group(1))

    def run_sim(acc, out):
        o = subprocess.run([str(sim), 'chain', str(n), '-o', str(out), '--accuracy', repr(acc), '--t-end', '1',
                            '--dt', '1'], capture_output=True, text=True, check=True).stdout
        return float(re.search(r'wall_s=([0-9.e+-]+)', o).group(1)), int(re.search(r'steps=(\d+)', o).group(1))

    ref, sky_ref = work / 'ref.csv', work / 'sky_ref.csv'
    run_sim(1e-12, ref)
    run_sky(1e-12, sky_ref)
    print('chain%d, t = 1 s; error = max |x, y, phi, vx, vy, w - Simbody at 1e-12| at t = 1 s' % n)
    print('skymbd at 1e-12 against Simbody at 1e-12: %.2e (the floor)' % error(sky_ref, ref))
    print('| tol | skymbd wall | steps | error | Simbody wall | steps | error |')
    print('|---:|---:|---:|---:|---:|---:|---:|')
    a, b = work / 'a.csv', work / 'b.csv'
    for k in range(3, kmax):
        tol = 10.0 ** -k
        ws, wb = [], []
        for _ in range(reps):
            w, sa = run_sky(tol, a)
            ws.append(w)
            w, sb = run_sim(tol, b)
            wb.append(w)
        print('| %g | %.2f ms | %d | %.2e | %.2f ms | %d | %.2e |' % (
            tol, 1e3 * statistics.median(ws), sa, error(a, ref), 1e3 * statistics.median(wb), sb, error(b, ref)))


if __name__ == '__main__':
    main()
