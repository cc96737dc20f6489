"""Reference values of the curve families on the spheres, the quaternions,
SO(3), SE(3) and the hyperboloid in 50-digit arithmetic (mpmath), from a fitted
curve's own arrays: the
truth against which the NumPy path and the compiled kernels are judged where
they disagree (near the cut locus, on tiny segments).

The maps are the exact ones (``exp_p(v) = cos|v| p + sin|v| / |v| v``, renormalised,
``log_p(q) = theta u / |u|``, SO(3) by unit quaternions, the nearer of ``+-q``
in its geodesics); derivatives are mpmath's (``mp.diff`` at 50 digits).
"""

import mpmath as mp
import numpy as np

from manifit.manifolds import quaternion_from_matrix

mp.mp.dps = 50


def _v(a):
    return [mp.mpf(float(x)) for x in np.ravel(a)]


def _dot(a, b):
    return mp.fsum(x * y for x, y in zip(a, b))


def _comb(a, x, b, y):
    return [a * xi + b * yi for xi, yi in zip(x, y)]


def exp(p, v):
    """``Sphere.exp``: ``cos|v| p + sinc|v| v``, renormalised."""
    nv = mp.sqrt(_dot(v, v))
    s = mp.sin(nv) / nv if nv else mp.mpf(1)
    x = _comb(mp.cos(nv), p, s, v)
    r = 1 / mp.sqrt(_dot(x, x))
    return [r * xi for xi in x]


def log(p, q, flip):
    if flip and _dot(p, q) < 0:
        q = [-x for x in q]
    d = _comb(1, q, -1, p)
    u = _comb(1, d, -_dot(p, d), p)
    nu = mp.sqrt(_dot(u, u))
    if nu == 0:
        return [0 * x for x in u]
    theta = 2 * mp.atan2(mp.sqrt(_dot(d, d)), mp.sqrt(_dot(_comb(1, q, 1, p), _comb(1, q, 1, p))))
    return [x * theta / nu for x in u]


def geo(p, q, t, flip):
    return exp(p, [t * x for x in log(p, q, flip)])


def _qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz]


def _hexp(p, v):
    """The hyperboloid's ``cosh(r) p + sinh(r) / r v``, ``r = |v|_L``."""
    r = mp.sqrt(max(_mink(v, v), 0))
    s = mp.sinh(r) / r if r else mp.mpf(1)
    return _comb(mp.cosh(r), p, s, v)


def _mink(a, b):
    return -a[0] * b[0] + mp.fsum(x * y for x, y in zip(a[1:], b[1:]))


def _hlog(p, q):
    c = -_mink(p, q)
    u = _comb(1, q, -c, p)
    nu = mp.sqrt(max(_mink(u, u), 0))
    if nu == 0:
        return [0 * x for x in u]
    return [x * mp.asinh(nu) / nu for x in u]


class _Space:
    """Points as flat lists of mpf: the sphere's or the hyperboloid's own, unit
    quaternions for SO(3), a unit quaternion and a translation for SE(3)."""

    def __init__(self, M):
        name = type(M).__name__
        self.se3 = name == "SE3"
        self.so3 = tuple(M.point_shape) == (3, 3)
        self.hyp = name == "Hyperbolic"
        self.flip = self.so3 or self.se3 or name == "Quaternions"

    def point(self, a):
        if self.se3:
            return _v(quaternion_from_matrix(a[:3, :3])) + _v(a[:3, 3])
        return _v(quaternion_from_matrix(a)) if self.so3 else _v(a)

    def tangent(self, p, R, v):
        """The tangent vector at the point `p` (stored as `R`) of the ambient `v`."""
        if not (self.so3 or self.se3):
            return [mp.mpf(float(x)) for x in np.ravel(v)]
        v = np.asarray(v)
        m = np.asarray(R)[:3, :3].T @ v[:3, :3]
        w = 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
        out = [x / 2 for x in _qmul(p[:4], _v(w) + [mp.mpf(0)])]
        return out + (_v(v[:3, 3]) if self.se3 else [])

    def exp(self, p, v):
        if self.hyp:
            return _hexp(p, v)
        if self.se3:
            return exp(p[:4], v[:4]) + _comb(1, p[4:], 1, v[4:])
        return exp(p, v)

    def geo(self, p, q, t):
        if self.hyp:
            return _hexp(p, [t * x for x in _hlog(p, q)])
        if self.se3:
            return geo(p[:4], q[:4], t, True) + _comb(1 - t, p[4:], t, q[4:])
        return geo(p, q, t, self.flip)

    def tangent_part(self, x, d):
        """The tangent part at `x` of the ambient second derivative `d`."""
        if self.hyp:
            return _comb(1, d, _mink(x, d), x)
        if self.se3:
            q = x[:4]
            return _comb(1, d[:4], -_dot(q, d[:4]) / _dot(q, q), q) + d[4:]
        return _comb(1, d, -_dot(x, d) / _dot(x, x), x)

    def out(self, x, d=None):
        """The value (d None) or a derivative in the manifold's coordinates:
        rotation matrices, ``R hat(omega)`` for SO(3) (4 x 4 blocks on SE(3))."""
        if not (self.so3 or self.se3):
            return x if d is None else d
        X, Y, Z, W = x[:4]
        R = [W * W + X * X - Y * Y - Z * Z, 2 * (X * Y - Z * W), 2 * (X * Z + Y * W),
             2 * (X * Y + Z * W), W * W - X * X + Y * Y - Z * Z, 2 * (Y * Z - X * W),
             2 * (X * Z - Y * W), 2 * (Y * Z + X * W), W * W - X * X - Y * Y + Z * Z]
        if d is None:
            r, tr, corner = R, x[4:], 1
        else:
            w = [2 * a for a in _qmul([-X, -Y, -Z, W], d[:4])[:3]]
            r = []
            for row in range(3):
                ri = R[3 * row:3 * row + 3]
                r += [ri[1] * w[2] - ri[2] * w[1], ri[2] * w[0] - ri[0] * w[2],
                      ri[0] * w[1] - ri[1] * w[0]]
            tr, corner = d[4:], 0
        if not self.se3:
            return r
        return r[0:3] + [tr[0]] + r[3:6] + [tr[1]] + r[6:9] + [tr[2]] + [0, 0, 0, corner]


def _bez(ctrl, t):
    s = 1 - t
    w = (s ** 3, 3 * s * s * t, 3 * s * t * t, t ** 3)
    return [mp.fsum(w[j] * ctrl[j][i] for j in range(4)) for i in range(len(ctrl[0]))]


def curve_function(c, k, j=()):
    """``tau -> B(tau)`` on segment `k` of curve `c` (batch element `j`), exact."""
    S = _Space(c._manifold)
    n = c.n_segments
    at = (lambda a: a[j]) if j != () else (lambda a: a)
    if c.method in ("blend", "unrolled"):
        d0, d1 = at(c._d[k]), at(c._d[k + 1])
        P0, P1 = S.point(d0), S.point(d1)
        left = [S.tangent(P0, d0, at(c._left[k, r])) for r in range(4)]
        right = [S.tangent(P1, d1, at(c._right[k, r])) for r in range(4)]

        def B(t):
            tc = min(max(t, 0), 1) if (k == 0 and t < 0) or (k == n - 1 and t > 1) else t
            w = tc * tc * (3 - 2 * tc)
            return S.geo(S.exp(P0, _bez(left, t)), S.exp(P1, _bez(right, t)), w)
    elif c.method == "tangent":
        ref = at(c._ref)
        P = S.point(ref)
        ctrl = [S.tangent(P, ref, at(c._ctrl[k, r])) for r in range(4)]

        def B(t):
            return S.exp(P, _bez(ctrl, t))
    elif c.method in ("bezier", "bezier-midpoint"):
        pts = [S.point(at(c._ctrl[k, r])) for r in range(4)]

        def B(t):
            x = pts
            for level in range(3):
                x = [S.geo(x[r], x[r + 1], t) for r in range(3 - level)]
            return x[0]
    else:
        d0, d1 = at(c._d[k]), at(c._d[k + 1])
        P0, P1 = S.point(d0), S.point(d1)
        tv = lambda P, d, a: S.tangent(P, d, at(a))  # noqa: E731
        if c.method == "bl1":
            p0, bp = tv(P0, d0, c._p[k]), tv(P0, d0, c._bplus[k])
            bm, p1 = tv(P1, d1, c._bminus[k]), tv(P1, d1, c._p[k + 1])
            a, b = S.point(at(c._bplus_pt[k])), S.point(at(c._bminus_pt[k]))

            def B(t):
                w = t * t * (3 - 2 * t)
                x0 = S.exp(P0, _comb(1, p0, t, _comb(1, bp, -1, p0)))
                x1 = S.geo(a, b, t)
                x2 = S.exp(P1, _comb(1, bm, t, _comb(1, p1, -1, bm)))
                return S.geo(S.geo(x0, x1, w), S.geo(x1, x2, w), w)
        else:
            a = [tv(P0, d0, x[k]) for x in (c._p, c._bplus, c._bminus_tr)]
            b = [tv(P1, d1, x[k + i]) for x, i in ((c._bplus_tr, 0), (c._bminus, 0), (c._p, 1))]

            def B(t):
                s = 1 - t
                w = t * t * (3 - 2 * t)
                q = lambda c3: [s * s * x + 2 * s * t * y + t * t * z  # noqa: E731
                                for x, y, z in zip(*c3)]
                return S.geo(S.exp(P0, q(a)), S.exp(P1, q(b)), w)
    return B, S


def reference(c, s, nu):
    """``c(s, nu, extrapolate=True)`` at the times `s`, exact (float64 rounded)."""
    s = np.atleast_1d(np.asarray(s, dtype=float))
    _, k, tau = c._locate(s, True)
    out = []
    batch = list(np.ndindex(*c.batch_shape)) or [()]
    for kk, tt in zip(k, tau):
        h = mp.mpf(float(c._h[kk]))
        vals = []
        for j in batch:
            B, S = curve_function(c, int(kk), j)
            t0 = mp.mpf(float(tt))
            x = B(t0)
            if nu == 0:
                r = S.out(x)
            else:
                d = [mp.diff(lambda t, i=i: B(t)[i], t0, nu) / h ** nu for i in range(len(x))]
                if nu == 2:
                    d = S.tangent_part(x, d)
                r = S.out(x, d)
            vals.append([float(v) for v in r])
        out.append(vals)
    shape = s.shape + tuple(c.batch_shape) + tuple(c._manifold.point_shape)
    return np.array(out).reshape(shape)
