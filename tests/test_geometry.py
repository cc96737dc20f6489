"""What a manifold declares about its geometry (manifolds/_base.py, "geometry"): the
declarations of every class, inherited by subclasses except the compiled layout,
and the tangent bases, orthonormal and tangent, found without ``dim`` too."""

import numpy as np
import pytest
from _manifolds import CASES

import manifit
from manifit.manifolds import (SE3, SO, SPD, Euclidean, Grassmann, Hyperbolic, Manifold,
                               Quaternions, Sphere, as_manifold)

DECLARED = [  # manifold, kernel_kind, rotation_kind, is_flat, ambient_metric, has jacobi
    (Euclidean(3), "euclidean", None, True, True, False),
    (Sphere(2), "sphere", None, False, True, True),
    (SO(3), "so3", "so3", False, True, True),
    (SO(4), None, None, False, True, True),
    (Quaternions(), "quat", "quat", False, False, True),
    (SE3(), "se3", "se3", False, False, True),
    (SPD(2), None, None, False, False, True),
    (SPD(2, metric="log-euclidean"), None, None, False, False, False),
    (Hyperbolic(2), None, None, False, False, True),
    (Grassmann(4, 2), None, None, False, False, False),
]


@pytest.mark.parametrize("M,kernel,rotation,flat,ambient,jac", DECLARED, ids=repr)
def test_declarations(M, kernel, rotation, flat, ambient, jac):
    assert M.kernel_kind == kernel and M.rotation_kind == rotation
    assert M.is_flat is flat and M.ambient_metric is ambient
    assert (M.jacobi() is not None) is jac


def test_a_subclass_inherits_the_geometry_but_not_the_compiled_layout():
    class MySphere(Sphere):
        pass

    class MyEuclidean(Euclidean):
        pass

    M = MySphere(2)
    assert M.kernel_kind is None and manifit.kernels.kind(M) is None
    assert M.jacobi() is not None and M.regression_model() is not None
    assert MyEuclidean(2).is_flat and MyEuclidean(2).kernel_kind is None
    # a class may declare its own layout again
    MySphere.kernel_kind = "sphere"
    assert MySphere(2).kernel_kind == "sphere"


def test_wrappers_take_the_generic_path():
    counted = manifit.CountingManifold(SO(3))
    assert counted.kernel_kind is None and counted.jacobi() is None
    assert counted.rotation_kind == "so3"              # its points are still rotations
    user = as_manifold(type("Line", (), {"point_shape": (1,), "exp": lambda s, p, v: p + v,
                                         "log": lambda s, p, q: q - p})())
    assert user.basis_dim is None and user.jacobi() is None and not user.is_flat


@pytest.mark.parametrize("M", CASES)
def test_tangent_basis_is_orthonormal_and_tangent(M):
    rng = np.random.default_rng(11)
    p = M.random_point(rng, (3,))
    E = M.tangent_basis(p)
    d = M.dim
    assert E.shape == (d,) + p.shape and M.basis_dim == d
    G = np.asarray(M.inner(p, E[:, None], E[None]))
    assert np.max(np.abs(G - np.eye(d)[..., None])) <= 1e-10
    for j in range(d):                                 # tangent: exp and log round trip
        back = M.log(p, M.exp(p, 1e-4 * E[j]))
        assert np.max(np.abs(back - 1e-4 * E[j])) <= 1e-8


def test_tangent_basis_finds_the_rank_without_dim():
    class NoDim(Manifold):
        """SPD(3) without its `dim`: the generic basis finds the rank."""
        point_shape = (3, 3)
        base = SPD(3)

        def exp(self, p, v):
            return self.base.exp(p, v)

        def log(self, p, q):
            return self.base.log(p, q)

        def inner(self, p, u, v):
            return self.base.inner(p, u, v)

        def random_tangent(self, p, rng=None, scale=1.0):
            return self.base.random_tangent(p, rng, scale)

    M = NoDim()
    p = SPD(3).random_point(np.random.default_rng(4), (2,))
    E = M.tangent_basis(p)
    assert E.shape == (6, 2, 3, 3) and M.basis_dim is None
    G = np.asarray(M.inner(p, E[:, None], E[None]))
    assert np.max(np.abs(G - np.eye(6)[..., None])) <= 1e-10
