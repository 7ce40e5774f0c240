#!/usr/bin/python3
"""The t = 0 row of a spatial reference CSV against its skymbd model file, by an independent
Newton-Euler solution in absolute (Cartesian) coordinates written from docs/model-format.md alone.

    /usr/bin/python3 spatial_t0.py MODEL.yaml REF.csv

Reads the model (bodies with mass, inertia [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centre of mass in
body axes, position, orientation [w, x, y, z] body -> global, velocity and angular velocity in global
axes; spherical and revolute joints with point_i, point_j, axis_i, axis_j; gravity), checks that
the joints hold at t = 0 in positions and velocities, solves

    [ M   Phi_q^T ] [ acc    ]   [ Q     ]
    [ Phi_q   0   ] [ lambda ] = [ gamma ],    M = diag(m_k I, A_k J_k A_k^T),
                                               Q = (m_k g, -w_k x (A_k J_k A_k^T) w_k),

for the centre-of-mass and angular accelerations (global axes), and prints the largest
difference from the CSV's first row in every column class, and the energy at t = 0.
Needs python3-yaml and numpy.
"""
import sys

import numpy as np
import yaml


def rot(q):
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def skew(a):
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def perpendicular(h):
    """the reference directions f, g normal to unit h (any pair: the rows only need f, g normal to h)."""
    k = int(np.argmin(np.abs(h)))
    e = np.zeros(3)
    e[k] = 1
    f = np.cross(h, e)
    f /= np.linalg.norm(f)
    return f, np.cross(h, f)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    model = yaml.safe_load(open(sys.argv[1]))
    with open(sys.argv[2]) as f:
        header = f.readline().strip().split(',')
        row = np.array([float(v) for v in f.readline().split(',')])
    assert model.get('dimension') == 3
    g = np.array(model.get('gravity', [0, -9.81, 0]), float)
    bodies = model['bodies']
    idx = {b['name']: k for k, b in enumerate(bodies)}
    n = len(bodies)
    m = [float(b['mass']) for b in bodies]
    A = [rot(b.get('orientation', [1, 0, 0, 0])) for b in bodies]
    r = [np.array(b['position'], float) for b in bodies]
    v = [np.array(b.get('velocity', [0, 0, 0]), float) for b in bodies]
    w = [np.array(b.get('angular_velocity', [0, 0, 0]), float) for b in bodies]
    JG = []
    for k, b in enumerate(bodies):
        I = b['inertia'] + [0, 0, 0] if len(b['inertia']) == 3 else b['inertia']
        J = np.array([[I[0], I[3], I[4]], [I[3], I[1], I[5]], [I[4], I[5], I[2]]], float)
        JG.append(A[k] @ J @ A[k].T)
    M = np.zeros((6 * n, 6 * n))
    Q = np.zeros(6 * n)
    for k in range(n):
        M[6 * k:6 * k + 3, 6 * k:6 * k + 3] = m[k] * np.eye(3)
        M[6 * k + 3:6 * k + 6, 6 * k + 3:6 * k + 6] = JG[k]
        Q[6 * k:6 * k + 3] = m[k] * g
        Q[6 * k + 3:6 * k + 6] = -np.cross(w[k], JG[k] @ w[k])
    rows, gam = [], []
    perr = verr = 0.0

    def body(name):
        return None if name == 'ground' else idx[name]

    def frame(k):  # A, r, v, w of a body or the ground
        if k is None:
            return np.eye(3), np.zeros(3), np.zeros(3), np.zeros(3)
        return A[k], r[k], v[k], w[k]

    for j in model.get('joints', []):
        i_, j_ = body(j['body_i']), body(j['body_j'])
        Ai, ri, vi, wi = frame(i_)
        Aj, rj, vj, wj = frame(j_)
        rho_i, rho_j = Ai @ np.array(j['point_i'], float), Aj @ np.array(j['point_j'], float)
        perr = max(perr, np.max(np.abs(ri + rho_i - rj - rho_j)))
        verr = max(verr, np.max(np.abs(vi + np.cross(wi, rho_i) - vj - np.cross(wj, rho_j))))
        # point rows: a_i - rho_i~ alpha_i - a_j + rho_j~ alpha_j = -w_i x (w_i x rho_i) + w_j x (w_j x rho_j)
        R = np.zeros((3, 6 * n))
        if i_ is not None:
            R[:, 6 * i_:6 * i_ + 3] = np.eye(3)
            R[:, 6 * i_ + 3:6 * i_ + 6] = -skew(rho_i)
        if j_ is not None:
            R[:, 6 * j_:6 * j_ + 3] = -np.eye(3)
            R[:, 6 * j_ + 3:6 * j_ + 6] = skew(rho_j)
        rows += list(R)
        gam += list(-np.cross(wi, np.cross(wi, rho_i)) + np.cross(wj, np.cross(wj, rho_j)))
        if j['type'] == 'revolute':
            hi = np.array(j['axis_i'], float)
            hi /= np.linalg.norm(hi)
            hj = np.array(j.get('axis_j', j['axis_i']), float)
            hj /= np.linalg.norm(hj)
            h = Aj @ hj
            perr = max(perr, np.max(np.abs(np.cross(Ai @ hi, h))))
            for u0 in perpendicular(hi):
                u = Ai @ u0  # u . h = 0 (u fixed in body i, h in body j)
                verr = max(verr, abs(np.cross(wi, u) @ h + u @ np.cross(wj, h)))
                R = np.zeros(6 * n)
                if i_ is not None:
                    R[6 * i_ + 3:6 * i_ + 6] = np.cross(u, h)
                if j_ is not None:
                    R[6 * j_ + 3:6 * j_ + 6] = np.cross(h, u)
                rows.append(R)
                gam.append(-(np.cross(wi, np.cross(wi, u)) @ h + 2 * np.cross(wi, u) @ np.cross(wj, h)
                             + u @ np.cross(wj, np.cross(wj, h))))
        elif j['type'] != 'spherical':
            sys.exit('only spherical and revolute joints: %s' % j['type'])
    P = np.array(rows).reshape(-1, 6 * n)
    K = np.block([[M, P.T], [P, np.zeros((len(P), len(P)))]])
    sol = np.linalg.lstsq(K, np.concatenate([Q, gam]), rcond=None)[0]
    acc = sol[:6 * n]
    E = sum(0.5 * m[k] * v[k] @ v[k] + 0.5 * w[k] @ JG[k] @ w[k] - m[k] * g @ r[k] for k in range(n))
    print('%s: joints at t = 0: position %.2e, velocity %.2e; constraint rows %d (rank %d); E(0) = %.17g J'
          % (sys.argv[1], perr, verr, len(P), np.linalg.matrix_rank(P), E))
    diffs = {}
    for k, b in enumerate(bodies):
        q = np.array(b.get('orientation', [1, 0, 0, 0]), float)
        q /= np.linalg.norm(q)
        ref = {'pos': r[k], 'quat': q, 'vel': v[k], 'angvel': w[k], 'acc': acc[6 * k:6 * k + 3],
               'angacc': acc[6 * k + 3:6 * k + 6]}
        cols = {'pos': 'x y z', 'quat': 'qw qx qy qz', 'vel': 'vx vy vz', 'angvel': 'wx wy wz', 'acc': 'ax ay az',
                'angacc': 'alphax alphay alphaz'}
        for c, names in cols.items():
            got = np.array([row[header.index(b['name'] + '.' + s)] for s in names.split()])
            d = np.max(np.abs(got - ref[c]))
            if c == 'quat':
                d = min(d, np.max(np.abs(got + ref[c])))
            diffs[c] = max(diffs.get(c, 0.0), d)
        diffs['scale acc'] = max(diffs.get('scale acc', 0.0), np.max(np.abs(acc[6 * k:6 * k + 6])))
    print('  CSV row t=%g against the file / Newton-Euler: ' % row[0] +
          ', '.join('%s %.2e' % (c, d) for c, d in diffs.items()))


if __name__ == '__main__':
    main()
