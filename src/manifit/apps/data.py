"""Embedded, seeded data sets of the demo and of the reproduction of Section 7.

Nothing is downloaded: every data set is either given by the paper (the circle
of Example 4.5) or drawn from a documented random model with a fixed seed.
"""

from __future__ import annotations

import numpy as np

__all__ = []


def circle_example():
    """Data of Example 4.5 / Figure 5a: angles -120, 179, 0, 181, 120 degrees at t = 0..4.

    Returns
    -------
    t : ndarray, shape (5,)
    y : ndarray, shape (5, 2)
        Points ``(cos a, sin a)`` of ``Sphere(1)``.
    """
    a = np.deg2rad([-120.0, 179.0, 0.0, 181.0, 120.0])
    return np.arange(5.0), np.stack([np.cos(a), np.sin(a)], axis=-1)


def sphere_example(rng=0):
    """Seven points near a wavy path on S^2 (seeded), at t = 0..6.

    The path is ``(longitude, latitude) = (0.45 t, 0.5 sin(0.9 t))``; each point
    gets ``N(0, 0.05^2)`` ambient noise and is normalised back to the sphere.
    """
    rng = np.random.default_rng(rng)
    t = np.arange(7.0)
    lon = 0.45 * t
    lat = 0.5 * np.sin(0.9 * t)
    x = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], -1)
    x = x + 0.05 * rng.standard_normal(x.shape)
    return t, x / np.linalg.norm(x, axis=-1, keepdims=True)


def plane_example(rng=0):
    """Section 7.2: six points of R^2 with N(0, 1) coordinates (seeded), at t = 0..5."""
    rng = np.random.default_rng(rng)
    return np.arange(6.0), rng.standard_normal((6, 2))


def _rotvec_to_matrix(r):
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(r).as_matrix()


def rotation_example(rng=0):
    """A tumbling body: ten noisy attitudes in SO(3) at t = 0..9 (seeded).

    The true attitude is ``R(t) = exp([w(t)]_x)`` with the rotation vector
    ``w(t) = (0.8 sin(0.45 t), 0.35 t, 0.6 cos(0.3 t))`` (radians); each datum is
    ``R(t_i) exp([e_i]_x)`` with ``e_i ~ N(0, 0.08^2 I_3)``.

    Returns
    -------
    t : ndarray, shape (10,)
    y : ndarray, shape (10, 3, 3)
    truth : callable
        ``truth(s)``, the noise-free attitudes at times `s`, shape ``(len(s), 3, 3)``.
    """
    rng = np.random.default_rng(rng)
    t = np.arange(10.0)

    def truth(s):
        s = np.asarray(s, dtype=float)
        w = np.stack([0.8 * np.sin(0.45 * s), 0.35 * s, 0.6 * np.cos(0.3 * s)], -1)
        return _rotvec_to_matrix(w)

    noise = _rotvec_to_matrix(0.08 * rng.standard_normal((len(t), 3)))
    return t, truth(t) @ noise, truth


def spd_example(rng=0):
    """A diffusion-tensor-like series in SPD(2): nine noisy 2x2 tensors at t = 0..8.

    True tensor ``P(t) = R(phi) diag(exp(a), exp(-a/2)) R(phi)^T`` with
    ``phi(t) = 0.25 t`` (the principal axis turns) and ``a(t) = 0.9 sin(0.5 t)``
    (it stretches and relaxes); each datum is ``P^{1/2} expm(E) P^{1/2}`` with
    ``E`` a symmetric matrix of ``N(0, 0.1^2)`` coordinates (affine-invariant noise).

    Returns
    -------
    t : ndarray, shape (9,)
    y : ndarray, shape (9, 2, 2)
    truth : callable
    """
    rng = np.random.default_rng(rng)
    t = np.arange(9.0)

    def truth(s):
        s = np.asarray(s, dtype=float)
        phi, a = 0.25 * s, 0.9 * np.sin(0.5 * s)
        c, sn = np.cos(phi), np.sin(phi)
        R = np.stack([np.stack([c, -sn], -1), np.stack([sn, c], -1)], -2)
        lam = np.stack([np.exp(a), np.exp(-0.5 * a)], -1)
        return (R * lam[..., None, :]) @ np.swapaxes(R, -1, -2)

    P = truth(t)
    e = 0.1 * rng.standard_normal((len(t), 2, 2))
    E = (e + np.swapaxes(e, -1, -2)) / np.sqrt(2.0)
    w, U = np.linalg.eigh(E)
    expE = (U * np.exp(w)[..., None, :]) @ np.swapaxes(U, -1, -2)
    lp, Up = np.linalg.eigh(P)
    half = (Up * np.sqrt(lp)[..., None, :]) @ np.swapaxes(Up, -1, -2)
    y = half @ expE @ half
    return t, 0.5 * (y + np.swapaxes(y, -1, -2)), truth


def geodesic_datasets(M, n_sets, length, rng=0, noise=0.1, n_points=6):
    """The random data of Section 7.3 (the paper does not say how it drew them).

    For each data set ``k``: a base point ``p_k`` uniform on `M`
    (``M.random_point``), a direction ``v_k`` Gaussian in ``T_{p_k} M``
    (``M.random_tangent``) rescaled to norm `length`, the geodesic
    ``gamma_k(s) = exp_{p_k}(s v_k)`` on ``[0, 1]``, and the points
    ``x_{p,k} = exp_{gamma_k(p/5)}(xi_{p,k})``, ``p = 0..5``, with ``xi_{p,k}``
    Gaussian tangent vectors of coordinate standard deviation `noise` in an
    orthonormal basis (``M.random_tangent(scale=noise)``).

    Returns
    -------
    ndarray, shape (n_points, n_sets, *M.point_shape)
        Data along axis 0, data sets along axis 1 (a batch for the fitting
        functions).
    """
    rng = np.random.default_rng(rng)
    p = M.random_point(rng, size=n_sets)
    v = M.random_tangent(p, rng)
    nv = np.asarray(M.norm(p, v)).reshape((n_sets,) + (1,) * M.point_ndim)
    v = v * (length / nv)
    s = np.arange(n_points) / (n_points - 1)
    g = M.exp(p[None], s.reshape((-1,) + (1,) * (M.point_ndim + 1)) * v[None])
    xi = M.random_tangent(g, rng, scale=noise)
    return M.exp(g, xi)


# ---------------------------------------------------------------------- wind field
def wind_field_factors(n_angles=33, grid=(42, 36), rank=20, rng=0, frobenius=None):
    r"""Synthetic stand-in for the wind-field covariances of the paper's [13].

    The original data (33 covariance matrices in :math:`S_+(3024, 20)` from CFD
    simulations) are not public.  This generator builds matrices of the same
    kind and size: the covariance of a Gaussian random wind field on a grid,
    of rank `rank`, whose anisotropy follows the prevailing-wind angle
    :math:`\theta_i = (i - 1)\pi/64`, ``i = 1..n_angles``.

    Model.  Grid points ``x`` on ``grid = (nx, ny)`` cells of unit spacing
    (``nx ny = 1512`` by default, so that the two wind components give 3024
    values).  The fluctuation of the wind is divergence-free, derived from a
    random stream function :math:`\psi(x) = \sum_j a_j \sigma_j \cos(k_j(\theta)
    \cdot x + \phi_j)` with independent :math:`a_j \sim N(0, 1)`:
    :math:`(u, v) = (\partial_y \psi, -\partial_x \psi)`.  The wave vectors
    :math:`k_j(\theta) = R(\theta) k_j^0` are fixed vectors rotated with the
    wind; :math:`k_j^0` has a long correlation length along the wind
    (:math:`|k_x| \sim 0.03`) and a short one across it
    (:math:`|k_y| \sim 0.12`), and the amplitudes decay like a turbulent spectrum,
    :math:`\sigma_j \propto |k_j^0|^{-11/6}`.  The covariance of the ``3024``
    values ``(u at every point, then v at every point)`` is exactly
    :math:`C(\theta) = G(\theta) G(\theta)^T` with the ``3024 x rank`` matrix
    ``G`` whose column ``j`` is the wind field of mode ``j``: a point of
    :math:`S_+(3024, 20)` given by its factor.  The phases and the
    :math:`k_j^0` are drawn once (seed `rng`).

    Parameters
    ----------
    n_angles : int
        Number of angles (33 in the paper).
    grid : (int, int)
        Grid size; ``2 * nx * ny`` values per field.
    rank : int
    rng : int or Generator
    frobenius : float, optional
        Scale all matrices by one factor so that the mean of
        :math:`\|C(\theta_i)\|_F` is this value (see Notes).

    Returns
    -------
    theta : ndarray, shape (n_angles,)
    factors : ndarray, shape (n_angles, 2 nx ny, rank)
        ``factors[i] @ factors[i].T`` is the covariance at ``theta[i]``.

    Notes
    -----
    The paper's noise ``C + 0.05 N``, ``N_lm ~ N(0, 1)``, "amounts to adding a
    MSE of about -9 dB": that fixes the scale of its matrices to
    :math:`\|C\|_F \approx 0.05\, p / 10^{-9/20} \approx 426` for ``p = 3024``.
    Passing ``frobenius=0.05 * p * 10**0.45`` reproduces that ratio.
    """
    rng = np.random.default_rng(rng)
    nx, ny = grid
    gx, gy = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="ij")
    xy = np.stack([gx.ravel() - (nx - 1) / 2, gy.ravel() - (ny - 1) / 2], -1)  # centred
    # Wave vectors in cycles per domain width, then radians per cell.
    cyc = np.stack([1.0 * rng.standard_normal(rank), 3.0 * rng.standard_normal(rank)], -1)
    cyc = cyc + np.sign(cyc) * np.array([0.25, 0.75])             # no (near) zero wave vector
    k0 = 2.0 * np.pi * cyc / max(nx, ny)
    amp = np.linalg.norm(k0, axis=-1) ** (-11.0 / 6.0)
    amp = amp / amp.max()
    phase = rng.uniform(0.0, 2.0 * np.pi, rank)
    theta = np.arange(n_angles) * np.pi / 64.0
    c, s = np.cos(theta), np.sin(theta)
    Rm = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)   # (A, 2, 2)
    k = np.einsum("aij,rj->ari", Rm, k0)                                # (A, rank, 2)
    arg = np.einsum("pi,ari->apr", xy, k) + phase                      # (A, P, rank)
    sn = -np.sin(arg) * amp                                            # d/dx of cos(.)
    u = sn * k[:, None, :, 1]                                          # d psi / dy
    v = -sn * k[:, None, :, 0]                                         # -d psi / dx
    G = np.concatenate([u, v], axis=1)                                 # (A, 2P, rank)
    if frobenius is not None:
        fro = np.linalg.norm(np.swapaxes(G, -1, -2) @ G, axis=(-2, -1))   # ||G G^T||_F
        G = G * np.sqrt(frobenius / fro.mean())
    return theta, G
