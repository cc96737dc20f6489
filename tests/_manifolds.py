"""Registry of manifold instances run through the contract suite.

Every manifold of manifit (and every later one) is listed here once; the
contract tests in ``test_manifold_contract.py`` run over all of them.

``LIMITED_CASES`` are manifolds that cannot meet the contract's long-geodesic
checks in float64 for a reason intrinsic to their representation (see the
comment there); ``test_manifolds_extra.py`` runs every other contract test on
them and the long-geodesic checks at a length that float64 can represent.
"""

import pytest

from manifit.manifolds import (
    SE3,
    SO,
    SPD,
    Euclidean,
    FixedRankPSD,
    Grassmann,
    Hyperbolic,
    Kendall,
    Product,
    Quaternions,
    Sphere,
)

CASES = [
    pytest.param(Euclidean(3), id="Euclidean(3)"),
    pytest.param(Euclidean(2, 2), id="Euclidean(2,2)"),
    pytest.param(Sphere(1), id="Sphere(1)"),
    pytest.param(Sphere(2), id="Sphere(2)"),
    pytest.param(Sphere(5), id="Sphere(5)"),
    pytest.param(SO(2), id="SO(2)"),
    pytest.param(SO(3), id="SO(3)"),
    pytest.param(SO(4), id="SO(4)"),
    pytest.param(SPD(1), id="SPD(1)"),
    pytest.param(SPD(1, metric="log-euclidean"), id="SPD(1,log-euclidean)"),
    pytest.param(Grassmann(3, 1), id="Grassmann(3,1)"),
    pytest.param(Grassmann(4, 2), id="Grassmann(4,2)"),
    pytest.param(Grassmann(6, 2), id="Grassmann(6,2)"),
    pytest.param(FixedRankPSD(3, 1), id="FixedRankPSD(3,1)"),
    pytest.param(FixedRankPSD(5, 2), id="FixedRankPSD(5,2)"),
    pytest.param(FixedRankPSD(8, 3), id="FixedRankPSD(8,3)"),
    pytest.param(SE3(), id="SE3"),
    pytest.param(Quaternions(), id="Quaternions"),
    pytest.param(Hyperbolic(1), id="Hyperbolic(1)"),
    pytest.param(Hyperbolic(2), id="Hyperbolic(2)"),
    pytest.param(Hyperbolic(5), id="Hyperbolic(5)"),
    pytest.param(Kendall(3, 2), id="Kendall(3,2)"),
    pytest.param(Kendall(5, 2), id="Kendall(5,2)"),
    pytest.param(Kendall(4, 3), id="Kendall(4,3)"),
    pytest.param(Kendall(6, 3), id="Kendall(6,3)"),
    pytest.param(Product(Sphere(2), Euclidean(2)), id="Product(Sphere(2),Euclidean(2))"),
    pytest.param(Product(SO(3), Grassmann(4, 2), Hyperbolic(2)),
                 id="Product(SO(3),Grassmann(4,2),Hyperbolic(2))"),
]

# SPD(n >= 2): a geodesic of length L reaches matrices whose eigenvalues,
# relative to the base point, spread over up to exp(sqrt(2) L); stored as a
# float64 matrix such a point determines its smallest relative eigenvalue, hence
# the logarithm, only to about eps * exp(spread).  At the contract's length 20
# for infinite injectivity radius that is 1e-5 .. 1e-4 relative (measured:
# 0.1-0.3 eps exp(spread) / L), above the contract's 1e-6 / 1e-7.
LIMITED_CASES = [
    pytest.param(SPD(2), id="SPD(2)"),
    pytest.param(SPD(3), id="SPD(3)"),
    pytest.param(SPD(2, metric="log-euclidean"), id="SPD(2,log-euclidean)"),
    pytest.param(SPD(3, metric="log-euclidean"), id="SPD(3,log-euclidean)"),
]
