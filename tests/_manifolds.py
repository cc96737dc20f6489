"""Registry of manifold instances run through the contract suite.

Every manifold of manifit (and every later one) is listed here once; the
contract tests in ``test_manifold_contract.py`` run over all of them.
"""

import pytest

from manifit.manifolds import SO, SPD, Euclidean, Sphere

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
    pytest.param(SPD(2), id="SPD(2)"),
    pytest.param(SPD(3), id="SPD(3)"),
    pytest.param(SPD(2, metric="log-euclidean"), id="SPD(2,log-euclidean)"),
    pytest.param(SPD(3, metric="log-euclidean"), id="SPD(3,log-euclidean)"),
]
