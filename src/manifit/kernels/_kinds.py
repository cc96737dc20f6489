"""The kernel kinds that the manifolds declare (``Manifold.kernel_kind``), with the
integer code that the compiled loops taking the kind as an argument use."""

__all__: list[str] = []

#: Kind -> integer code (the loops generic over the sphere S^n, the quaternions
#: and SO(3)).
KIND_CODES = {"sphere": 0, "quat": 1, "so3": 2}
