"""The tool point of a serial chain on many configurations, compiled (numba).

:func:`drakerelax.robot.chain.chain_positions` carries one point from the tool back to
the world, joint by joint. In numpy that is a dozen (N,) temporaries per joint and,
above all, libm's sine and cosine, which numpy calls one value at a time (≈ 9 ns each;
the 2 × 15,006 of a case-A path cost 0.28 ms, more than the rest of the chain). Here
the configurations go through in blocks that stay in the cache, every step is a loop
the compiler vectorises, and the sine and cosine are :func:`_sincos`: fdlibm's
argument reduction and kernel polynomials (as in FreeBSD's and musl's libm), written
without branches so that they vectorise too. They are within 1 ulp of glibc's (tested
in tests/test_pipeline.py) and equal to them on ≈ 97 % of arguments (measured). Times
in benchmarks/bench_pipeline.py. ``cache=True`` keeps the compiled code between processes.
"""

import math

import numpy as np
from numba import njit

#: Step motions of the encoded chain (chain.position_steps).
FIXED, ABOUT_COORDINATE_AXIS, ABOUT_AXIS, ALONG_AXIS = 0, 1, 2, 3

# fdlibm (e_rem_pio2.c, k_sin.c, k_cos.c): π/2 in three parts of 33 bits, the first two
# exact when multiplied by a small integer, and the minimax polynomials on [-π/4, π/4].
_INV_PIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
#: Beyond this |x| the three-part reduction loses bits: libm takes over (never for a
#: joint angle).
_REDUCTION_LIMIT = 1.0e5
#: Configurations per block: the block's few (BLOCK,) arrays stay in the L1 cache.
_BLOCK = 256


@njit(cache=True, error_model="numpy")
def _sincos(x, n, s, c):
    """s[i], c[i] = sin x[i], cos x[i] for i < n, within 1 ulp."""
    for i in range(n):
        xi = x[i]
        fn = math.floor(xi * _INV_PIO2 + 0.5)  # the quadrant
        t = xi - fn * _PIO2_1  # exact
        w = fn * _PIO2_2
        r = t - w
        w = fn * _PIO2_2T - ((t - r) - w)
        y0 = r - w  # the reduced argument as y0 + y1, |y0| ≤ π/4
        y1 = (r - y0) - w
        z = y0 * y0
        v = z * y0
        poly = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
        sin_r = y0 - ((z * (0.5 * y1 - v * poly) - y1) - v * _S1)
        poly = z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
        hz = 0.5 * z
        one_minus = 1.0 - hz
        cos_r = one_minus + (((1.0 - one_minus) - hz) + (z * poly - y0 * y1))
        quadrant = fn - 4.0 * math.floor(fn * 0.25)
        odd = quadrant == 1.0 or quadrant == 3.0
        a = cos_r if odd else sin_r
        b = sin_r if odd else cos_r
        s[i] = -a if quadrant >= 2.0 else a
        c[i] = -b if (quadrant == 1.0 or quadrant == 2.0) else b
    for i in range(n):  # a separate loop, so that the one above stays branch-free
        if abs(x[i]) > _REDUCTION_LIMIT:
            s[i], c[i] = math.sin(x[i]), math.cos(x[i])


@njit(cache=True, error_model="numpy")
def sincos(x):
    """sin x and cos x of a 1-D array by :func:`_sincos` (for the tests)."""
    s, c = np.empty_like(x), np.empty_like(x)
    _sincos(x, x.shape[0], s, c)
    return s, c


@njit(cache=True, error_model="numpy")
def positions(motion, coordinate, joint, axis, R, p, Q, out):
    """Fill ``out`` (N, 3) with the chain's end point for the configurations Q (N, nq).

    Step s (last joint first) moves the point by its joint ``joint[s]`` -- a rotation
    about coordinate axis ``coordinate[s]`` (``axis[s]`` holds its sign), about the unit
    ``axis[s]``, or a translation along it -- then applies the fixed transform
    (R[s], p[s]): v ← R (M(q) v) + p.
    """
    v0, v1, v2 = np.empty(_BLOCK), np.empty(_BLOCK), np.empty(_BLOCK)
    angle, sn, cs = np.empty(_BLOCK), np.empty(_BLOCK), np.empty(_BLOCK)
    for start in range(0, Q.shape[0], _BLOCK):
        n = min(_BLOCK, Q.shape[0] - start)
        v0[:n] = 0.0
        v1[:n] = 0.0
        v2[:n] = 0.0
        for s in range(motion.shape[0]):
            kind, j = motion[s], joint[s]
            if kind == ABOUT_COORDINATE_AXIS or kind == ABOUT_AXIS:
                sign = 1.0
                if kind == ABOUT_COORDINATE_AXIS and axis[s, coordinate[s]] < 0:
                    sign = -1.0
                for i in range(n):
                    angle[i] = sign * Q[start + i, j]
                _sincos(angle, n, sn, cs)
            if kind == ABOUT_COORDINATE_AXIS:
                # Only the two coordinates across the axis mix.
                k = coordinate[s]
                a, b = (v1, v2) if k == 0 else ((v2, v0) if k == 1 else (v0, v1))
                for i in range(n):
                    ai, bi = a[i], b[i]
                    a[i] = cs[i] * ai - sn[i] * bi
                    b[i] = sn[i] * ai + cs[i] * bi
            elif kind == ABOUT_AXIS:  # Rodrigues
                a0, a1, a2 = axis[s, 0], axis[s, 1], axis[s, 2]
                for i in range(n):
                    x0, x1, x2 = v0[i], v1[i], v2[i]
                    dot = (a0 * x0 + a1 * x1 + a2 * x2) * (1.0 - cs[i])
                    v0[i] = x0 * cs[i] + (a1 * x2 - a2 * x1) * sn[i] + a0 * dot
                    v1[i] = x1 * cs[i] + (a2 * x0 - a0 * x2) * sn[i] + a1 * dot
                    v2[i] = x2 * cs[i] + (a0 * x1 - a1 * x0) * sn[i] + a2 * dot
            elif kind == ALONG_AXIS:
                a0, a1, a2 = axis[s, 0], axis[s, 1], axis[s, 2]
                for i in range(n):
                    qi = Q[start + i, j]
                    v0[i] += a0 * qi
                    v1[i] += a1 * qi
                    v2[i] += a2 * qi
            r00, r01, r02 = R[s, 0, 0], R[s, 0, 1], R[s, 0, 2]
            r10, r11, r12 = R[s, 1, 0], R[s, 1, 1], R[s, 1, 2]
            r20, r21, r22 = R[s, 2, 0], R[s, 2, 1], R[s, 2, 2]
            p0, p1, p2 = p[s, 0], p[s, 1], p[s, 2]
            for i in range(n):
                x0, x1, x2 = v0[i], v1[i], v2[i]
                v0[i] = r00 * x0 + r01 * x1 + r02 * x2 + p0
                v1[i] = r10 * x0 + r11 * x1 + r12 * x2 + p1
                v2[i] = r20 * x0 + r21 * x1 + r22 * x2 + p2
        for i in range(n):
            out[start + i, 0], out[start + i, 1], out[start + i, 2] = v0[i], v1[i], v2[i]


@njit(cache=True, error_model="numpy")
def position_jacobians(motion, coordinate, joint, axis, R, p, Q, out, jac):
    """As :func:`positions`, and the positional Jacobian ∂p/∂q of each end point.

    Forward mode along the same steps: each joint's tangent vector is born at its step
    (a × v for a rotation, a for a translation, in that step's frame) and is then carried
    to the world by the rotations of the outer steps only (a tangent has no offset).

    Parameters
    ----------
    jac : ndarray, shape (N, 3, nq)
        Filled with ∂p/∂q (zero columns for joints off the chain).
    """
    nq = Q.shape[1]
    t = np.zeros((nq, 3))
    # The step each joint's tangent is born at: before it, it is zero and is not turned.
    born = np.full(nq, motion.shape[0])
    for s in range(motion.shape[0]):
        if motion[s] != FIXED and born[joint[s]] > s:
            born[joint[s]] = s
    for i in range(Q.shape[0]):
        v0, v1, v2 = 0.0, 0.0, 0.0
        t[:, :] = 0.0
        for s in range(motion.shape[0]):
            kind, j = motion[s], joint[s]
            if kind == ABOUT_COORDINATE_AXIS or kind == ABOUT_AXIS:
                a0, a1, a2 = axis[s, 0], axis[s, 1], axis[s, 2]
                if kind == ABOUT_COORDINATE_AXIS:
                    a0, a1, a2 = 0.0, 0.0, 0.0
                    sign = 1.0 if axis[s, coordinate[s]] > 0 else -1.0
                    if coordinate[s] == 0:
                        a0 = sign
                    elif coordinate[s] == 1:
                        a1 = sign
                    else:
                        a2 = sign
                c, sn = math.cos(Q[i, j]), math.sin(Q[i, j])
                # Rodrigues on the point and on every tangent born so far.
                for r in range(nq + 1):
                    if r < nq and born[r] >= s:
                        continue
                    if r < nq:
                        x0, x1, x2 = t[r, 0], t[r, 1], t[r, 2]
                    else:
                        x0, x1, x2 = v0, v1, v2
                    dot = (a0 * x0 + a1 * x1 + a2 * x2) * (1.0 - c)
                    y0 = x0 * c + (a1 * x2 - a2 * x1) * sn + a0 * dot
                    y1 = x1 * c + (a2 * x0 - a0 * x2) * sn + a1 * dot
                    y2 = x2 * c + (a0 * x1 - a1 * x0) * sn + a2 * dot
                    if r < nq:
                        t[r, 0], t[r, 1], t[r, 2] = y0, y1, y2
                    else:
                        v0, v1, v2 = y0, y1, y2
                # d/dq (Rot(a, q) v) = a × (Rot(a, q) v)
                t[j, 0] += a1 * v2 - a2 * v1
                t[j, 1] += a2 * v0 - a0 * v2
                t[j, 2] += a0 * v1 - a1 * v0
            elif kind == ALONG_AXIS:
                qi = Q[i, j]
                v0 += axis[s, 0] * qi
                v1 += axis[s, 1] * qi
                v2 += axis[s, 2] * qi
                t[j, 0] += axis[s, 0]
                t[j, 1] += axis[s, 1]
                t[j, 2] += axis[s, 2]
            for r in range(nq):
                if born[r] > s:
                    continue
                x0, x1, x2 = t[r, 0], t[r, 1], t[r, 2]
                t[r, 0] = R[s, 0, 0] * x0 + R[s, 0, 1] * x1 + R[s, 0, 2] * x2
                t[r, 1] = R[s, 1, 0] * x0 + R[s, 1, 1] * x1 + R[s, 1, 2] * x2
                t[r, 2] = R[s, 2, 0] * x0 + R[s, 2, 1] * x1 + R[s, 2, 2] * x2
            x0, x1, x2 = v0, v1, v2
            v0 = R[s, 0, 0] * x0 + R[s, 0, 1] * x1 + R[s, 0, 2] * x2 + p[s, 0]
            v1 = R[s, 1, 0] * x0 + R[s, 1, 1] * x1 + R[s, 1, 2] * x2 + p[s, 1]
            v2 = R[s, 2, 0] * x0 + R[s, 2, 1] * x1 + R[s, 2, 2] * x2 + p[s, 2]
        out[i, 0], out[i, 1], out[i, 2] = v0, v1, v2
        for r in range(nq):
            jac[i, 0, r], jac[i, 1, r], jac[i, 2, r] = t[r, 0], t[r, 1], t[r, 2]
