"""Fused per-time evaluation of the curve classes on the sphere, the quaternions
and SO(3): one loop over the evaluation times, no intermediate arrays; with the
location of the times (finite and domain checks, segment, local time) compiled
once for every family, and the finiteness check of the values
(:mod:`manifit.kernels._drive`; in NumPy for the serial evaluation).

A curve class declares what its kernel needs: ``curve.kernel_family`` names its
family formula (:mod:`manifit.kernels._families`), ``curve._kernel_arrays(layout)``
returns its arrays in the point layout of its manifold
(:class:`manifit.kernels._layouts.Layout`), or None where it has no kernel.
The arrays are made once per curve (:class:`Prepared`); each order of
derivatives (0: values, 1: and velocities, 2: and accelerations) compiles its
own rows function of the same formula on first use.
"""

from __future__ import annotations

import numpy as np

from ._drive import _locate
from ._families import kernel
from ._layouts import Layout

__all__: list[str] = []

# Times per block of the drivers: about this many values.
_BLOCK = 4096
_NO_TIMES = np.empty(0)


class Prepared:
    """The arrays of one curve in the kernel's layout, the kernels to run and the
    knots for locating the times."""

    def __init__(self, curve, family, layout, arrays):
        self.family = family
        self.layout = layout
        # copies: writeable (one compiled specialisation) and owned by the kernel
        self.args = (layout.B,) + tuple(np.array(a, dtype=np.float64).reshape(-1)
                                        for a in arrays)
        t = np.array(curve._t, dtype=np.float64)
        fuzz = 1e-12 * (t[-1] - t[0])
        # the domain with the tolerance of ManifoldCurve._locate, same operations
        self.loc = (t, np.array(curve._h, dtype=np.float64), float(t[0] - fuzz),
                    float(t[-1] + fuzz))
        self.Q = 2 if family == "circle" else layout.Q
        self.W = layout.B * self.Q
        self.step = max(16, _BLOCK // max(self.W, 1))
        self._kernels = {}

    def kernels(self, order, rates=None):
        """``(rows, parallel)`` of this curve's family at `order` (`rates`: the
        angular velocities, order 1)."""
        kern = self._kernels.get((order, rates))
        if kern is None:
            kern = self._kernels[order, rates] = kernel(self.family, self.layout, order, rates)
        return kern

    @property
    def rows(self):
        """The rows function of the values."""
        return self.kernels(0)[0]

    def run(self, k, tau, out, nthreads, s=None, mode=0, order=0, rates=None):
        """Evaluate into the flat `out` (``order + 1`` blocks: values, velocities,
        accelerations; `rates` "body" or "space": one block of angular velocities,
        3 entries a value) at `k`, `tau` (mode 0), or locate the times `s` into
        `k`, `tau` first (mode 1: clipped to the domain, 2: extrapolated) and
        check the values; returns the (blocks, 3) error table of the drivers."""
        rows, par = self.kernels(1 if rates else order, rates)
        W, step = self.W, self.step
        if rates:
            W = 3 * self.layout.B
            step = max(16, _BLOCK // max(W, 1))
        out = out.reshape(-1)
        # one block a thread (serial: one block, on this thread), the same driver
        step = max(step, -(-k.size // nthreads)) if nthreads else max(k.size, 1)
        err = np.empty((max(1, -(-k.size // step)), 3), dtype=np.int64)
        par(self.args, self.loc + (mode,), _NO_TIMES if s is None else s, k, tau, out,
            err, step, W, nthreads or 1)
        return err


def prepare(curve, kind):
    """A :class:`Prepared` for `curve` on a manifold of kernel `kind` ("sphere",
    "quat", "so3"), or None where its class declares no kernel."""
    family = curve.kernel_family
    declare = getattr(curve, "_kernel_arrays", None)
    if family is None or declare is None:
        return None
    B = int(np.prod(curve._batch_shape, dtype=np.int64))
    layout = Layout(kind, int(curve._manifold.point_shape[-1]), B)
    arrays = declare(layout)
    if arrays is None:
        return None
    return Prepared(curve, family, layout, arrays)
