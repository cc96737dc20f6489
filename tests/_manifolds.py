"""Registry of manifold instances run through the contract suite.

Every manifold of manifit (and every later one) is listed here once; the
contract tests in ``test_manifold_contract.py`` run over all of them.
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
    pytest.param(SPD(2), id="SPD(2)"),
    pytest.param(SPD(3), id="SPD(3)"),
    pytest.param(SPD(2, metric="log-euclidean"), id="SPD(2,log-euclidean)"),
    pytest.param(SPD(3, metric="log-euclidean"), id="SPD(3,log-euclidean)"),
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
    # m >= 3: the contract's fixed lengths 0.7 and 1.4 must stay below the
    # cut distance of random directions, which holds for k well above m.
    pytest.param(Kendall(10, 3), id="Kendall(10,3)"),
    pytest.param(Product(Sphere(2), Euclidean(2)), id="Product(Sphere(2),Euclidean(2))"),
    pytest.param(Product(SO(3), Grassmann(4, 2), Hyperbolic(2)),
                 id="Product(SO(3),Grassmann(4,2),Hyperbolic(2))"),
]
