#!/usr/bin/python3
"""Agreement window of two trajectory CSVs (same header convention as skymbd / compare.py).

    /usr/bin/python3 agree_window.py a.csv b.csv [--level 1e-6] [--class ang]

For the chosen quantity class (pos = .x .y, ang = .phi, vel = .vx .vy .w, acc = .ax .ay .alpha,
all = every class), prints the largest report time T such that at every common report time
t <= T the max absolute difference over the class's columns is <= level, the first time it is
exceeded, and the max difference within the window. Rows are matched by t (1e-9 s).
"""
import argparse
import sys

import numpy as np

CLASS_OF = {'x': 'pos', 'y': 'pos', 'phi': 'ang', 'vx': 'vel', 'vy': 'vel', 'w': 'vel',
            'ax': 'acc', 'ay': 'acc', 'alpha': 'acc'}


def read(path):
    with open(path) as f:
        header = f.readline().strip().split(',')
    return header, np.genfromtxt(path, delimiter=',', skip_header=1, ndmin=2)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('a')
    ap.add_argument('b')
    ap.add_argument('--level', type=float, default=1e-6)
    ap.add_argument('--class', dest='cls', default='ang', choices=['pos', 'ang', 'vel', 'acc', 'all'])
    o = ap.parse_args()
    ha, da = read(o.a)
    hb, db = read(o.b)
    cols = [c for c in ha if '.' in c and c in hb and
            (o.cls == 'all' or CLASS_OF.get(c.rsplit('.', 1)[1]) == o.cls)]
    if not cols:
        sys.exit('no common columns of class %s' % o.cls)
    ta, tb = da[:, ha.index('t')], db[:, hb.index('t')]
    ia, ib = [], []
    for i, t in enumerate(ta):
        j = int(np.argmin(np.abs(tb - t)))
        if abs(tb[j] - t) <= 1e-9:
            ia.append(i)
            ib.append(j)
    d = np.max(np.abs(da[np.ix_(ia, [ha.index(c) for c in cols])] -
                      db[np.ix_(ib, [hb.index(c) for c in cols])]), axis=1)
    t = ta[ia]
    bad = np.nonzero(~(d <= o.level))[0]
    if len(bad) == 0:
        k = len(t)
        first = 'never (within the common span [%g, %g] s)' % (t[0], t[-1])
    else:
        k = bad[0]
        first = 't=%.6g s (diff %.3e)' % (t[k], d[k])
    win = t[k - 1] if k > 0 else float('nan')
    inside = float(np.max(d[:k])) if k > 0 else float('nan')
    print('class=%s level=%g columns=%d times=%d' % (o.cls, o.level, len(cols), len(t)))
    print('window=%.6gs  first_exceeded=%s  max_diff_in_window=%.3e  max_diff_overall=%.3e'
          % (win, first, inside, float(np.max(d))))


if __name__ == '__main__':
    main()
