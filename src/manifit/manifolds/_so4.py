r"""SO(4) as a pair of unit quaternions: the double cover :math:`S^3 \times S^3 \to SO(4)`.

Every rotation of :math:`\mathbb R^4 = \mathbb H` is :math:`x \mapsto a x \bar b` for
unit quaternions :math:`a, b`, unique up to the joint sign :math:`(-a, -b)`: the
matrix is :math:`X = L(a) R(\bar b)` (left and right multiplication), bilinear in
:math:`(a, b)`.  The sixteen matrices :math:`B_{kl} = L(e_k) R(\bar e_l)` are signed
permutations, orthogonal in the Frobenius product with :math:`\|B_{kl}\|^2 = 4`, so
:math:`\langle X, B_{kl} \rangle / 4 = a_k b_l`: the rank-one matrix
:math:`a b^T` gives :math:`a` and :math:`b` back.  A tangent vector
:math:`V = \sum (\dot a_k b_l + a_k \dot b_l) B_{kl}` gives
:math:`G = \dot a b^T + a \dot b^T` the same way, with :math:`\dot a = G b`,
:math:`\dot b = G^T a`, and :math:`\|V\|_F^2 = 4 (|\dot a|^2 + |\dot b|^2)`: the
bi-invariant Frobenius metric of SO(4) is four times the product metric of the
two unit spheres.  The map is a local isometry up to that factor, so geodesics,
Bézier curves and the variational objective (up to the factor 4) are those of
the pair, which splits into two problems on :math:`S^3`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["IsoclinicCover"]


def _left(q):
    """The matrices of ``x -> q x`` (quaternions ``(w, x, y, z)``), shape (..., 4, 4)."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.stack([np.stack([w, -x, -y, -z], -1), np.stack([x, w, -z, y], -1),
                     np.stack([y, z, w, -x], -1), np.stack([z, -y, x, w], -1)], -2)


def _right(q):
    """The matrices of ``x -> x q``, shape (..., 4, 4)."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.stack([np.stack([w, -x, -y, -z], -1), np.stack([x, w, z, -y], -1),
                     np.stack([y, -z, w, x], -1), np.stack([z, y, -x, w], -1)], -2)


_E = np.eye(4)
_CONJ = np.array([1.0, -1.0, -1.0, -1.0])
#: B[k, l] = L(e_k) R(conj(e_l)), shape (4, 4, 4, 4)
_B = np.einsum("kij,ljm->klim", _left(_E), _right(_E * _CONJ))


class IsoclinicCover:
    """The pair ``(a, b)`` of unit quaternions of SO(4) rotations and tangent
    vectors, and back (see the module notes); pairs stacked as ``(..., 2, 4)``."""

    #: ``|V|_F^2 = factor (|a'|^2 + |b'|^2)``
    factor = 4.0

    @staticmethod
    def outer(X):
        """``<X, B_kl> / 4``, shape (..., 4, 4)."""
        return np.einsum("...im,klim->...kl", np.asarray(X, dtype=float), _B) / 4.0

    def pairs(self, X):
        """Unit quaternion pairs ``(..., 2, 4)`` of the rotations `X` (``(..., 4, 4)``),
        each up to the joint sign."""
        A = self.outer(X)                                   # a b^T
        col = np.argmax(np.sum(A * A, axis=-2), axis=-1)    # the column of largest norm
        a = np.take_along_axis(A, col[..., None, None], axis=-1)[..., 0]
        a = a / np.linalg.norm(a, axis=-1, keepdims=True)
        b = np.einsum("...kl,...k->...l", A, a)
        b = b / np.linalg.norm(b, axis=-1, keepdims=True)
        return np.stack([a, b], axis=-2)

    @staticmethod
    def continuous(q, axis=0):
        """`q` (pairs) with the joint sign of each chosen along `axis` so that
        consecutive pairs are nearest (the sum of both inner products >= 0)."""
        q = np.moveaxis(q, axis, 0)
        dots = np.sum(q[1:] * q[:-1], axis=(-2, -1))
        flips = np.cumprod(np.where(dots < 0, -1.0, 1.0), axis=0)
        out = q.copy()
        out[1:] *= flips[..., None, None]
        return np.moveaxis(out, 0, axis)

    @staticmethod
    def near(q, ref):
        """The joint representatives of `q` nearest `ref` (pairs)."""
        s = np.sum(q * ref, axis=(-2, -1))
        return np.where((s < 0)[..., None, None], -q, q)

    @staticmethod
    def matrices(q):
        """The rotations ``L(a) R(conj(b))`` of pairs `q`."""
        return _left(q[..., 0, :]) @ _right(q[..., 1, :] * _CONJ)

    def tangents(self, V, q):
        """Tangent vectors `V` (``(..., 4, 4)``) at the rotations of pairs `q` to pair
        tangents ``(..., 2, 4)``."""
        G = self.outer(V)
        a, b = q[..., 0, :], q[..., 1, :]
        da = np.einsum("...kl,...l->...k", G, b)
        db = np.einsum("...kl,...k->...l", G, a)
        da = da - np.sum(da * a, axis=-1, keepdims=True) * a
        db = db - np.sum(db * b, axis=-1, keepdims=True) * b
        return np.stack([da, db], axis=-2)

    @staticmethod
    def matrix_tangents(q, u):
        """Pair tangents `u` at pairs `q` to tangent vectors of SO(4)."""
        a, b, da, db = q[..., 0, :], q[..., 1, :], u[..., 0, :], u[..., 1, :]
        G = da[..., :, None] * b[..., None, :] + a[..., :, None] * db[..., None, :]
        return np.einsum("...kl,klim->...im", G, _B)
