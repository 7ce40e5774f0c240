#!/usr/bin/env python3
"""Work-precision of every skymbd integrator against Simbody's RKF, RKM and CPodes (issue 10).

For each model and each tolerance 1e-3 ... 1e-10, runs t = 0 ... 1 s with report step 1 s:
  skymbd (build/bin/skymbd, proposed solver, NR tol = min(tol, 1e-3) ... tight, see NR_TOL):
    rkf45 (paper norm, tol), dopri5 (paper norm, tol), dopri5 and tsit5 (rms, rtol = atol = tol),
    bs32, bdf, genalpha (rms, rtol = atol = tol); tsit5 rms with --projection violated
  Simbody 3.7 (build/validation/simbody_ref, joint coordinates): fehlberg (RKF), merson (RKM),
    cpodes (BDF), accuracy = tol, constraint tolerance = accuracy
and prints each run's time (the program's own clock around its simulation: skymbd's "wall",
simbody_ref's "wall_s"; median of REPS runs, skymbd and Simbody interleaved), its accepted steps
and its error at t = 1 s: the largest absolute difference over every x, y, phi, vx, vy, w.

The error is against the independent references of tests/reference/data for chain7 and fourbar
(relative joint angles / one generalised coordinate, SciPy DOP853 at 1e-12), and against a tight
run for the other chains (Simbody merson at accuracy 1e-12; skymbd dopri5 at rms 1e-12 is
printed against it: the floor of the comparison).

Then, at each error level 1e-2 ... 1e-9, the time of the fastest skymbd integrator and of the
fastest Simbody integrator to reach it (log-log interpolation along each method's curve, only
inside its measured range) and their ratio; and a PNG of the curves when --png is given (gnuplot).

Usage: bench/work_precision.py [--models chain7,fourbar,chain64,chain1024] [--reps 3]
                               [--kmax 10] [--build build] [--png docs/work_precision.png]
"""
import argparse
import math
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SKY_METHODS = [  # label, skymbd options (tol substituted)
    ('rkf45 paper', ['--integrator', 'rkf45', '--tol', '{tol}']),
    ('dopri5 paper', ['--integrator', 'dopri5', '--tol', '{tol}']),
    ('dopri5 rms', ['--integrator', 'dopri5', '--error-norm', 'rms', '--rtol', '{tol}', '--atol', '{tol}']),
    ('tsit5 rms', ['--integrator', 'tsit5', '--error-norm', 'rms', '--rtol', '{tol}', '--atol', '{tol}']),
    # q corrected only where |Phi| > NR tol (Simbody's default); the velocities every step
    ('tsit5 rms violated', ['--integrator', 'tsit5', '--error-norm', 'rms', '--rtol', '{tol}', '--atol', '{tol}',
                            '--projection', 'violated']),
    ('bs32 rms', ['--integrator', 'bs32', '--error-norm', 'rms', '--rtol', '{tol}', '--atol', '{tol}']),
    ('bdf rms', ['--integrator', 'bdf', '--error-norm', 'rms', '--rtol', '{tol}', '--atol', '{tol}']),
    ('genalpha rms', ['--integrator', 'genalpha', '--error-norm', 'rms', '--rtol', '{tol}', '--atol', '{tol}']),
]
SIM_METHODS = [('Simbody RKF', 'fehlberg'), ('Simbody RKM', 'merson'), ('Simbody CPodes', 'cpodes')]


def rows(path):
    lines = [l for l in Path(path).read_text().splitlines() if l.strip()]
    head = lines[0].split(',')
    return [dict(zip(head, map(float, l.split(',')))) for l in lines[1:]]


def at(path, t):
    for r in rows(path):
        if abs(r['t'] - t) < 1e-9:
            return r
    raise RuntimeError('%s has no row at t = %g' % (path, t))


def error(path, ref_row, which=r'\.(x|y|phi|vx|vy|w)$'):
    a = at(path, 1.0)
    return max(abs(a[c] - ref_row[c]) for c in ref_row if re.search(which, c))


def nr_tol(tol):
    # the projection tolerance: as tight as the integration (the manifold error then stays
    # below the integration error), not looser than the default 1e-3
    return min(tol, 1e-3)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--models', default='chain7,fourbar,chain64,chain1024')
    ap.add_argument('--reps', type=int, default=3)
    ap.add_argument('--kmax', type=int, default=10)
    ap.add_argument('--build', default='build')
    ap.add_argument('--png', default='')
    ap.add_argument('--kmin', type=int, default=3)
    ap.add_argument('--simbody', default='fehlberg,merson,cpodes',
                    help="Simbody's integrators to run (CPodes' dense Jacobian takes 36 s at 1e-3 on chain1024)")
    args = ap.parse_args()
    build = Path(args.build)
    sky, sim = build / 'bin' / 'skymbd', build / 'validation' / 'simbody_ref'
    work = Path(tempfile.mkdtemp(prefix='work-precision-'))

    def run_sky(model, opts, tol, out):
        cmd = [str(sky), 'run', str(model), '-o', str(out), '--t-end', '1', '--report-step', '1',
               '--nr-tol', repr(nr_tol(tol))] + [o.format(tol=repr(tol)) for o in opts]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            return None
        o = p.stdout
        return float(re.search(r'wall ([0-9.e+-]+) s', o).group(1)), int(re.search(r'steps (\d+) accepted', o).group(1))

    def run_sim(mech, integ, acc, out):
        cmd = [str(sim)] + mech + ['-o', str(out), '--accuracy', repr(acc), '--t-end', '1', '--dt', '1',
                                   '--integrator', integ]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            return None
        o = p.stdout
        return float(re.search(r'wall_s=([0-9.e+-]+)', o).group(1)), int(re.search(r'steps=(\d+)', o).group(1))

    curves = {}  # (model, label) -> [(error, seconds, tol, steps)]
    for name in args.models.split(','):
        stiff = name.startswith('springchain')
        if name == 'fourbar':
            model, mech = ROOT / 'examples' / 'fourbar.yaml', ['fourbar']
        elif stiff:
            # chainN with a rotational spring-damper at every joint, k = 1e5, c = 1 (skymbd gen
            # springchain); Simbody's program has no springs: skymbd's own methods only
            # springchainN, or springchainNcC for damping C instead of 1
            m = re.fullmatch(r'springchain(\d+)(?:c([0-9.e+-]+))?', name)
            model, mech = work / (name + '.yaml'), None
            with open(model, 'w') as f:
                subprocess.run([str(sky), 'gen', 'springchain', m.group(1), '--damping', m.group(2) or '1'], stdout=f,
                               check=True)
        else:
            n = int(name[len('chain'):])
            model, mech = work / (name + '.yaml'), ['chain', str(n)]
            with open(model, 'w') as f:
                subprocess.run([str(sky), 'gen', 'chain', str(n)], stdout=f, check=True)
        ref_csv = ROOT / 'tests' / 'reference' / 'data' / (name + '.csv')
        if ref_csv.exists():
            ref_row, ref_what = at(ref_csv, 1.0), 'the independent reference (tests/reference/data)'
        elif stiff:
            ref_csv = work / (name + '_ref.csv')
            if run_sky(model, SKY_METHODS[2][1], 1e-12, ref_csv) is None:
                sys.exit('skymbd dopri5 failed at 1e-12 on ' + name)
            ref_row, ref_what = at(ref_csv, 1.0), 'skymbd dopri5 rms at 1e-12 (NR tol 1e-12)'
        else:
            ref_csv = work / (name + '_ref.csv')
            if run_sim(mech, 'merson', 1e-12, ref_csv) is None:
                sys.exit('simbody_ref failed at accuracy 1e-12 on ' + name)
            ref_row, ref_what = at(ref_csv, 1.0), 'Simbody RKM at accuracy 1e-12'
        print('\n### %s, t = 1 s: error against %s' % (name, ref_what))
        if not stiff:
            floor_csv = work / (name + '_floor.csv')
            run_sky(model, SKY_METHODS[2][1], 1e-12, floor_csv)
            print('skymbd dopri5 rms 1e-12 against it: %.2e (the floor)\n' % error(floor_csv, ref_row))
        print('| method | tol | time | steps | error | in x, y, phi | in vx, vy, w |')
        print('|---|---:|---:|---:|---:|---:|---:|')
        out = work / 'out.csv'
        for k in range(args.kmin, args.kmax + 1):
            tol = 10.0 ** -k
            sim_methods = [m for m in SIM_METHODS if m[1] in args.simbody.split(',')]
            for label, opts in SKY_METHODS + ([] if stiff else sim_methods):
                times, steps, err, perr, verr = [], 0, None, None, None
                for _ in range(args.reps):
                    r = run_sim(mech, opts, tol, out) if label.startswith('Simbody') else run_sky(model, opts, tol, out)
                    if r is None:
                        break
                    times.append(r[0])
                    steps = r[1]
                    err = error(out, ref_row)
                    perr, verr = error(out, ref_row, r'\.(x|y|phi)$'), error(out, ref_row, r'\.(vx|vy|w)$')
                if err is None:
                    print('| %s | %g | failed | | | | |' % (label, tol))
                    continue
                sec = statistics.median(times)
                curves.setdefault((name, label), []).append((err, sec, tol, steps, perr))
                print('| %s | %g | %.3g ms | %d | %.2e | %.2e | %.2e |' % (label, tol, 1e3 * sec, steps, err, perr, verr))
        # the fastest of each side at each error level
        if stiff:
            implicit = lambda label: label.startswith(('bdf', 'genalpha'))
            level_table(curves, name, 'explicit', 'implicit', implicit, range(1, 10), 0, 'in every component')
            level_table(curves, name, 'explicit', 'implicit', implicit, range(1, 10), 4, 'in x, y, phi')
        else:
            level_table(curves, name, 'skymbd', 'Simbody', lambda label: label.startswith('Simbody'), range(2, 10), 0,
                        'in every component', first_over_second=True)
    if args.png:
        plot(curves, args.models.split(','), work, args.png)


def level_table(curves, name, first, second, is_second, levels, column, what, first_over_second=False):
    """At each error level 10^-k, the fastest method of each side to reach it (time_at) and the
    ratio of their times (second / first, or first / second); column 0: the error in every
    component, 4: in the positions."""
    print('\n| error level (%s) | fastest %s | time | fastest %s | time | %s |' % (
        what, first, second, first + ' / ' + second if first_over_second else second + ' / ' + first))
    print('|---:|---|---:|---|---:|---:|')
    for lev in levels:
        e = 10.0 ** -lev
        best = {}
        for (mname, label), pts in curves.items():
            if mname != name:
                continue
            t = time_at([(p[column], p[1]) for p in pts], e)
            if t is None:
                continue
            side = second if is_second(label) else first
            if side not in best or t < best[side][1]:
                best[side] = (label, t)
        if first in best and second in best:
            a, b = best[first][1], best[second][1]
            print('| %g | %s | %.3g ms | %s | %.3g ms | %.3f |' % (
                e, best[first][0], 1e3 * a, best[second][0], 1e3 * b, a / b if first_over_second else b / a))
        else:
            print('| %g | %s | | %s | | |' % (e, best.get(first, ('(not reached)',))[0],
                                              best.get(second, ('(not reached)',))[0]))


def time_at(pts, e):
    """Time to reach error e along a curve: log-log interpolation between the two measured points
    around e (the curve sorted by error), or the fastest measured point with an error at most e
    (a method whose loosest run is already below e, held there by its stability: its time does
    not fall further); None when no point reaches e."""
    pts = sorted(pts, key=lambda p: -p[0])  # from large error to small
    best = None
    for (e0, t0, *_), (e1, t1, *_) in zip(pts, pts[1:]):
        if e1 <= e <= e0 and e0 > 0 and e1 > 0:
            if e0 == e1:
                t = min(t0, t1)
            else:
                s = (math.log(e) - math.log(e0)) / (math.log(e1) - math.log(e0))
                t = math.exp(math.log(t0) + s * (math.log(t1) - math.log(t0)))
            best = t if best is None else min(best, t)
    # any measured point with an error at most e and a time below the interpolated one
    for ek, tk, *_ in pts:
        if ek <= e:
            best = tk if best is None else min(best, tk)
    return best


def plot(curves, models, work, png):
    script = ['set terminal pngcairo size 1400,%d enhanced font "DejaVu Sans,10" linewidth 1.3' % (420 * ((len(models) + 1) // 2)),
              "set output '%s'" % png, 'set multiplot layout %d,2' % ((len(models) + 1) // 2),
              'set logscale xy', 'set format x "10^{%L}"', 'set format y "10^{%L}"', 'set grid',
              'set xlabel "error at t = 1 s (max |x, y, phi, vx, vy, w|)"', 'set ylabel "time [s]"',
              'set key outside right']
    for m in models:
        plots = []
        for (name, label), pts in curves.items():
            if name != m:
                continue
            f = work / ('%s_%s.dat' % (m, label.replace(' ', '_')))
            f.write_text(''.join('%.6e %.6e\n' % (e, t) for e, t, *_ in sorted(pts)))
            style = 'dashtype 2' if label.startswith('Simbody') else 'dashtype 1'
            plots.append("'%s' using 1:2 with linespoints %s title '%s'" % (f, style, label))
        script.append('set title "%s"' % m)
        script.append('plot ' + ', '.join(plots))
    script.append('unset multiplot')
    subprocess.run(['gnuplot'], input='\n'.join(script) + '\n', text=True, check=True)
    print('\nwrote', png)


if __name__ == '__main__':
    main()
