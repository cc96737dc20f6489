"""Batched small-matrix helpers shared by the matrix manifolds.

Everything here acts on the last two axes and broadcasts along the leading
ones.  Nothing is public: the manifolds import what they need.
"""

from __future__ import annotations

import math

import numpy as np

__all__: list[str] = []


def _mT(a):
    """Transpose of the last two axes."""
    return np.swapaxes(a, -1, -2)


def _sym(a):
    """Symmetric part; the result is exactly symmetric in floating point."""
    return 0.5 * (a + _mT(a))


def _skew(a):
    """Skew-symmetric part; the result is exactly skew in floating point."""
    return 0.5 * (a - _mT(a))


def _require_point_shape(p, point_shape, name="p"):
    """`p` as a float array whose trailing axes are `point_shape` (else ValueError)."""
    p = np.asarray(p, dtype=float)
    k = len(point_shape)
    if p.ndim < k or p.shape[p.ndim - k:] != tuple(point_shape):
        raise ValueError(
            f"`{name}` must have shape (..., {', '.join(map(str, point_shape))}) "
            f"(point_shape = {tuple(point_shape)}); got {name}.shape = {p.shape}."
        )
    return p


def _finite_or_zero(p, ndim):
    """(mask of finite points, `p` with non-finite points replaced by zeros)."""
    axes = tuple(range(-ndim, 0))
    finite = np.all(np.isfinite(p), axis=axes)
    return finite, np.where(finite.reshape(finite.shape + (1,) * ndim), p, 0.0)


def _sylvester_sym(d, w, c):
    """Solve ``P X + X P = C`` for P = w diag(d) w^T symmetric (eigh already done).

    Entries whose coefficient ``d_i + d_j`` vanishes (to rounding, relative to
    ``max |d|``) are set to zero: that is the minimum-norm solution when P is
    singular with two zero eigenvalues.
    """
    den = d[..., :, None] + d[..., None, :]
    scale = np.max(np.abs(d), axis=-1)[..., None, None]
    ok = np.abs(den) > 64 * np.finfo(float).eps * scale
    ct = _mT(w) @ c @ w
    xt = np.where(ok, ct / np.where(ok, den, 1.0), 0.0)
    return w @ xt @ _mT(w)


def _procrustes(h, e, special=False):
    """``Q - I`` for the orthogonal ``Q`` maximising ``trace(Q^T M)``, ``M = h + e``.

    Parameters
    ----------
    h : ndarray, shape=[..., m, m]
        Exactly symmetric part of ``M`` known in advance (e.g. ``Y^T Y``).
    e : ndarray, shape=[..., m, m]
        The rest of ``M`` (small when the two points are close).
    special : bool
        Restrict ``Q`` to SO(m) (the smallest singular direction is flipped
        when ``det(U V^T) < 0``) instead of O(m).

    Returns
    -------
    ndarray, shape=[..., m, m]
        ``Q - I``, returned as such because callers apply ``Q`` as
        ``Z + Z (Q - I)``: a ``Q`` stored as a matrix near the identity carries a
        rounding of ``eps`` per entry, large against the log of nearby points.

    Notes
    -----
    The SVD ``M = U S V^T`` gives ``Q = U V^T`` to an absolute accuracy of
    about ``eps * cond(M)``, too coarse when ``M`` is nearly symmetric positive
    definite and ``Q`` nearly the identity.  One Newton step on the stationarity
    condition ``skew(Q^T M) = 0`` fixes this: the residual is evaluated as
    ``skew((Q - I)^T h + Q^T e)``, which never forms the large product
    ``Q^T h`` whose rounding would swamp it; the correction ``X`` (skew) solves
    ``X P + P X = 2 skew(Q^T M)`` with ``P = sym(Q^T M)`` and is applied as the
    Cayley transform ``Q (I - X/2)^{-1} (I + X/2)``, which stays orthogonal, in
    the form ``Q - I + Q (I - X/2)^{-1} X``.  Near the identity the SVD's ``Q``
    is first replaced by the exactly orthogonal Cayley transform of the skew
    part of ``2 (Q - I)(Q + I)^{-1}``, because its own orthogonality defect
    (about ``eps``) is as large as the quantities sought.
    """
    m = h + e
    u, _, vt = np.linalg.svd(m)
    if special:
        d = np.sign(np.linalg.det(u @ vt))
        d = np.where(d == 0, 1.0, d)
        u = np.concatenate([u[..., :-1], u[..., -1:] * d[..., None, None]], axis=-1)
    eye = np.eye(m.shape[-1])
    e0 = u @ vt - eye
    # Near the identity, re-express Q exactly orthogonally as a Cayley transform:
    # the SVD's Q is orthogonal only to ~eps, a defect as large as the log of
    # nearby points.  K = 2 (Q - I)(Q + I)^{-1} is skew for orthogonal Q.
    near = np.linalg.norm(e0, ord=2, axis=(-2, -1)) < 1.0
    if np.any(near):
        a = np.where(near[..., None, None], 2.0 * eye + _mT(e0), eye)   # invertible
        k = _skew(2.0 * _mT(np.linalg.solve(a, _mT(e0))))
        e0 = np.where(near[..., None, None], np.linalg.solve(eye - 0.5 * k, k), e0)
    q = eye + e0
    s = _skew(_mT(e0) @ h + e + _mT(e0) @ e)
    dp, wp = np.linalg.eigh(_sym(_mT(q) @ m))
    x = _skew(_sylvester_sym(dp, wp, 2.0 * s))
    return e0 + q @ np.linalg.solve(eye - 0.5 * x, x)


def _horizontal(y, g):
    """Orthogonal projection of `g` onto ``{xi : y^T xi symmetric}``.

    The vertical space of the right action of O(m) at `y` is ``{y W : W skew}``;
    the projection is ``g - y W`` with ``y^T y W + W y^T y = y^T g - g^T y``.
    """
    d, w = np.linalg.eigh(_sym(_mT(y) @ y))
    c = _mT(y) @ g
    om = _skew(_sylvester_sym(d, w, c - _mT(c)))
    return g - y @ om


def gram_basis(M, p, d=None):
    """The generic :meth:`~manifit.manifolds.Manifold.tangent_basis` of `M` at `p`:
    ``d + 2`` vectors ``M.random_tangent`` orthonormalised by their Gram matrix."""
    p = np.asarray(p, dtype=float)
    if d is None:
        try:
            d = int(M.dim)
        except (NotImplementedError, AttributeError, TypeError):
            d = None
    K = (d if d is not None else math.prod(M.point_shape)) + 2
    rng = np.random.default_rng(12345)
    c = np.stack([np.asarray(M.random_tangent(p, rng), dtype=float) for _ in range(K)])
    G = np.stack([np.asarray(M.inner(p, c[a][None], c)) for a in range(K)])  # (K, K, ...)
    G = np.moveaxis(G, (0, 1), (-2, -1))
    lam, U = np.linalg.eigh(0.5 * (G + np.swapaxes(G, -1, -2)))
    if d is None:
        d = int(np.min(np.sum(lam > 1e-10 * lam[..., -1:], axis=-1)))
    lam, U = lam[..., -d:], U[..., -d:]
    coef = U / np.sqrt(lam)[..., None, :]                               # (..., K, d)
    cf = c.reshape(c.shape[:c.ndim - M.point_ndim] + (math.prod(M.point_shape),))
    return np.einsum("k...a,...kj->j...a", cf, coef).reshape((d,) + p.shape)


def _expm_skew(om):
    r"""``expm`` of skew-symmetric matrices, batched.

    With :math:`\Omega^T \Omega = Q \,\mathrm{diag}(\theta^2)\, Q^T` (the squared
    angles of the planes of rotation, each twice, and zeros),
    :math:`e^\Omega = \cos\Theta + \mathrm{sinc}\,\Theta\; \Omega` where
    :math:`\cos\Theta = Q \,\mathrm{diag}(\cos\theta)\, Q^T` and likewise
    ``sinc``; both are smooth functions of :math:`\theta^2`, so a cluster of
    nearly equal angles (the identity included) costs no accuracy.  The
    product with ``Omega`` is symmetrised (the two factors commute exactly).
    """
    om = np.asarray(om, dtype=float)
    x, q = np.linalg.eigh(_mT(om) @ om)
    th = np.sqrt(np.maximum(x, 0.0))
    qt = _mT(q)
    cos = (q * np.cos(th)[..., None, :]) @ qt
    sinc = (q * np.sinc(th / np.pi)[..., None, :]) @ qt
    return cos + 0.5 * (sinc @ om + om @ sinc)


def _logm_rotation(r):
    r"""The principal ``logm`` of rotation matrices, batched (angles in [0, pi]).

    The symmetric part :math:`C = (R + R^T)/2` has eigenvalues
    :math:`\cos\theta` (``eigh``: :math:`C = Q \,\mathrm{diag}(c)\, Q^T`), the
    skew part :math:`S = (R - R^T)/2` commutes with it and maps each
    eigenvector ``q`` to a vector of length :math:`\sin\theta`, so that
    :math:`\theta = \mathrm{atan2}(|S q|, c)` (accurate for small and large
    angles alike) and :math:`\log R = G S` with
    :math:`G = Q \,\mathrm{diag}(\theta / \sin\theta)\, Q^T` (its skew part).
    At the cut locus (an angle of exactly pi, where ``S`` vanishes on its
    plane) the deterministic choice: the eigenvectors of ``C`` for the
    eigenvalue -1, in ``eigh``'s order, paired as ``(q_0, q_1), (q_2, q_3), ...``,
    each pair a plane rotated by +pi from its first vector towards its second.
    """
    r = np.asarray(r, dtype=float)
    c, s = _sym(r), _skew(r)
    cv, q = np.linalg.eigh(c)
    sv = np.linalg.norm(s @ q, axis=-2)
    th = np.arctan2(sv, cv)
    cut = (sv <= 8.0 * np.finfo(float).eps) & (cv < 0.0)
    g = np.where(cut, 0.0, 1.0 / np.sinc(np.where(cut, 0.0, th) / np.pi))
    gm = (q * g[..., None, :]) @ _mT(q)
    out = _skew(gm @ s)            # = (G S + S G) / 2, exactly skew
    if cut.any():
        # eigh sorts ascending: the eigenvalues -1 come first, an even number of them
        m = -(-np.sum(cut, axis=-1) // 2)
        for j in range(int(m.max())):
            a, b = q[..., :, 2 * j], q[..., :, 2 * j + 1]
            plane = b[..., :, None] * a[..., None, :] - a[..., :, None] * b[..., None, :]
            out = out + np.where((j < m)[..., None, None], np.pi * plane, 0.0)
    return out
