#!/usr/bin/python3
"""Checks of spatial trajectory CSVs (simbody_ref's spatial cases; the columns of validation/README.md:
t, then per body x y z qw qx qy qz vx vy vz wx wy wz ax ay az alphax alphay alphaz).

    /usr/bin/python3 spatial_check.py agree a.csv b.csv [--level L]
        per quantity class, the max absolute difference of two runs over their common report
        times (rows matched by t to 1e-9 s), where and in which column it is largest, and with
        --level the first time it is exceeded. Quaternions are compared up to sign, per body
        and row: min(|q_a - q_b|, |q_a + q_b|) (max norm).
    /usr/bin/python3 spatial_check.py consistency a.csv
        the columns against each other, from 5-point central differences in t (interior rows):
        v = dr/dt, a = dv/dt, alpha = dw/dt, and w = 2 (dq/dt) q* (the angular velocity in
        GLOBAL axes; body axes would be 2 q* dq/dt), and |q| = 1. Needs a small report step
        (the difference error is ~ dt^4 f^(5) / 30).
"""
import argparse
import sys

import numpy as np

CLASSES = [('pos', ['x', 'y', 'z']), ('quat', ['qw', 'qx', 'qy', 'qz']), ('vel', ['vx', 'vy', 'vz']),
           ('angvel', ['wx', 'wy', 'wz']), ('acc', ['ax', 'ay', 'az']),
           ('angacc', ['alphax', 'alphay', 'alphaz'])]


def read(path):
    with open(path) as f:
        header = f.readline().strip().split(',')
    data = np.genfromtxt(path, delimiter=',', skip_header=1, ndmin=2)
    bodies = []
    for h in header[1:]:
        b = h.rsplit('.', 1)[0]
        if b not in bodies:
            bodies.append(b)
    return header, data, bodies


def col(header, data, body, q):
    return data[:, header.index(body + '.' + q)]


def agree(o):
    ha, da, ba = read(o.a)
    hb, db, bb = read(o.b)
    if ba != bb:
        sys.exit('the bodies differ: %s / %s' % (ba, bb))
    ta, tb = da[:, 0], db[:, 0]
    ia, ib = [], []
    for i, t in enumerate(ta):
        j = int(np.argmin(np.abs(tb - t)))
        if abs(tb[j] - t) <= 1e-9:
            ia.append(i)
            ib.append(j)
    da, db, t = da[ia], db[ib], ta[ia]
    print('%s vs %s: %d common report times in [%g, %g] s' % (o.a, o.b, len(t), t[0], t[-1]))
    worst = np.zeros(len(t))
    for name, qs in CLASSES:
        d = np.zeros(len(t))
        where = ''
        best = -1.0
        for b in ba:
            if name == 'quat':
                qa = np.stack([col(ha, da, b, q) for q in qs], 1)
                qb = np.stack([col(hb, db, b, q) for q in qs], 1)
                e = np.minimum(np.max(np.abs(qa - qb), 1), np.max(np.abs(qa + qb), 1))
                if np.max(e) > best:
                    best, where = np.max(e), b + '.q'
                d = np.maximum(d, e)
            else:
                for q in qs:
                    e = np.abs(col(ha, da, b, q) - col(hb, db, b, q))
                    if np.max(e) > best:
                        best, where = np.max(e), b + '.' + q
                    d = np.maximum(d, e)
        worst = np.maximum(worst, d)
        k = int(np.argmax(d))
        line = '  %-6s max |diff| = %.3e at t = %g (%s)' % (name, d[k], t[k], where)
        if o.level is not None:
            bad = np.nonzero(~(d <= o.level))[0]
            line += '; first > %g: %s' % (o.level, 'never' if len(bad) == 0 else 't = %g' % t[bad[0]])
        print(line)


def deriv(f, h):
    """5-point central difference at the interior rows 2..n-3."""
    return (f[:-4] - 8 * f[1:-3] + 8 * f[3:-1] - f[4:]) / (12 * h)


def consistency(o):
    h, d, bodies = read(o.a)
    t = d[:, 0]
    dt = np.diff(t)
    if len(t) < 5 or np.max(np.abs(dt - dt[0])) > 1e-9 * max(1.0, t[-1]):
        sys.exit('need >= 5 equally spaced rows')
    step = dt[0]
    print('%s: %d rows, report step %g s: the columns against 5-point differences' % (o.a, len(t), step))
    for b in bodies:
        c = lambda q: col(h, d, b, q)
        r = np.stack([c('x'), c('y'), c('z')], 1)
        v = np.stack([c('vx'), c('vy'), c('vz')], 1)
        a = np.stack([c('ax'), c('ay'), c('az')], 1)
        w = np.stack([c('wx'), c('wy'), c('wz')], 1)
        al = np.stack([c('alphax'), c('alphay'), c('alphaz')], 1)
        q = np.stack([c('qw'), c('qx'), c('qy'), c('qz')], 1)
        qd = deriv(q, step)
        qi = q[2:-2]
        # w_global = 2 qdot (x) conj(q), vector part; w_body = 2 conj(q) (x) qdot
        def mul(p, s):
            pw, pv, sw, sv = p[:, :1], p[:, 1:], s[:, :1], s[:, 1:]
            return np.hstack([pw * sw - np.sum(pv * sv, 1, keepdims=True), pw * sv + sw * pv + np.cross(pv, sv)])
        conj = qi * np.array([1, -1, -1, -1])
        wg = 2 * mul(qd, conj)[:, 1:]
        wb = 2 * mul(conj, qd)[:, 1:]
        e = lambda x, y: np.max(np.abs(x - y))
        print('  %s: |q|-1 %.1e; v-dr/dt %.2e; a-dv/dt %.2e; alpha-dw/dt %.2e; w-2(dq/dt)q* %.2e '
              '(against body axes 2q*dq/dt: %.2e); scales |v| %.3g |a| %.3g |w| %.3g |alpha| %.3g'
              % (b, np.max(np.abs(np.linalg.norm(q, axis=1) - 1)), e(v[2:-2], deriv(r, step)),
                 e(a[2:-2], deriv(v, step)), e(al[2:-2], deriv(w, step)), e(w[2:-2], wg), e(w[2:-2], wb),
                 np.max(np.abs(v)), np.max(np.abs(a)), np.max(np.abs(w)), np.max(np.abs(al))))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest='cmd', required=True)
    p = sub.add_parser('agree')
    p.add_argument('a')
    p.add_argument('b')
    p.add_argument('--level', type=float)
    p = sub.add_parser('consistency')
    p.add_argument('a')
    o = ap.parse_args()
    agree(o) if o.cmd == 'agree' else consistency(o)


if __name__ == '__main__':
    main()
