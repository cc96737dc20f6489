"""``manifit reproduce``: the paper's numbers, asserted (Section 7.1 to 1%, 7.2, Tables 1-3),
and the quick forms of Sections 7.3 and 7.4."""

import os

import numpy as np
import pytest

from manifit.apps import reproduce as R
from manifit import manifolds


@pytest.fixture(scope="module")
def s71():
    return R.section_71(None, figures=False)


def test_71_acceleration_within_1_percent_of_the_paper(s71):
    acc = s71.numbers["acceleration"]
    for m, paper in R.PAPER_71.items():
        assert abs(acc[m] - paper) / paper < 0.01, (m, acc[m], paper)
        if m != "unwrap":       # the printed digits (Opt: 17.74 against the paper's 17.8)
            assert abs(acc[m] - paper) <= 0.05 + 1e-9, (m, acc[m], paper)


def test_71_interpolation_and_optimal_lift(s71):
    err = s71.numbers["interpolation_error"]
    for m in ("bezier", "blend", "bl1", "bl2", "tangent", "unwrap"):
        assert err[m] < 1e-6
    assert err["bezier-midpoint"] == pytest.approx(np.pi, rel=1e-6)    # Example 4.5
    opt = s71.numbers["opt_angles"]
    shift = np.round((opt[0] - R.PAPER_OPT_ANGLES[0]) / 360) * 360
    np.testing.assert_allclose(opt - shift, R.PAPER_OPT_ANGLES, atol=1e-6)
    integ = s71.numbers["integral"]
    assert integ["unwrap"] < min(integ[m] for m in ("bezier", "blend", "bl1", "bl2", "tangent"))


def test_72_natural_spline():
    sec = R.section_72(None, figures=False, n_sets=10)
    d = sec.numbers["max_distance"]
    for m in ("bezier", "bezier-midpoint", "blend", "tangent"):
        assert d[m] < 1e-10
    for m in ("bl1", "bl2"):
        assert d[m] > 1e-2
    assert max(sec.numbers["max_distance_half"].values()) < 1e-12     # equal at t = k/2
    assert all(r[-1] == "agrees" for r in sec.tables[0].rows)


def test_tables_1_to_3():
    sec = R.section_tables(None)
    assert sec.numbers["table1"] == R.PAPER_TABLE1
    for m, count in sec.numbers["table3"].items():
        assert count == R.PAPER_TABLE3[m](5)
    t2 = sec.numbers["table2"]
    assert t2["blend"]["eval"] == (3.0, 1.0) and t2["tangent"]["eval"] == (1.0, 0.0)
    for m in ("bezier", "bl1", "bl2"):
        pe, pl = R.PAPER_TABLE2[m]
        assert t2[m]["eval"][0] <= pe and t2[m]["eval"][1] <= pl
    assert t2["blend"]["build"] == {"exp": 0, "log": 36}


def test_73_quick():
    sec = R.section_73(None, figures=False, n_sets=6, lengths=(1.0,), num=200, progress=False)
    acc = sec.numbers["mean_acceleration"]
    for man in ("S2", "SO3"):
        blend, ts = acc[(man, 1.0, "blend")], acc[(man, 1.0, "tangent")]
        assert acc[(man, 1.0, "bl1")] > 1.5 * blend and acc[(man, 1.0, "bl2")] > 1.2 * blend
        assert abs(ts / blend - 1) < 0.05
    assert len(sec.tables[1].rows) == 2


@pytest.mark.slow
def test_73_full_claims():
    """With 1000 data sets: TS is not above Blend for short geodesics, but is above it for
    geodesics of length 4 on S^2 (docs/errata.md)."""
    sec = R.section_73(None, figures=False, n_sets=1000, lengths=(1.0, 4.0), progress=False)
    acc = sec.numbers["mean_acceleration"]
    assert acc[("S2", 1.0, "tangent")] / acc[("S2", 1.0, "blend")] < 1.0
    assert acc[("S2", 4.0, "tangent")] / acc[("S2", 4.0, "blend")] > 1.03


@pytest.mark.skipif(getattr(manifolds, "FixedRankPSD", None) is None,
                    reason="no FixedRankPSD manifold")
def test_74_quick():
    sec = R.section_74(None, figures=False, quick=True, progress=False)
    assert not sec.numbers.get("skipped")
    assert max(sec.numbers["interp_error"].values()) < 1e-6
    raw, projected = sec.numbers["noise_db"]
    assert raw == pytest.approx(-9.0, abs=0.1) and projected < raw
    lams = sec.numbers["lams_paper"]
    tr, va = sec.numbers["mse"]["clean:blend"]
    assert tr[-1] < tr[0] - 50                  # interpolation as lambda grows
    trn, van = sec.numbers["mse"]["noisy:blend"]
    best = lams[int(np.argmin(van))]
    assert 1 <= best <= 1e4                      # denoising at an intermediate lambda


def test_74_skipped_without_the_manifold(monkeypatch):
    monkeypatch.delattr(manifolds, "FixedRankPSD", raising=False)
    sec = R.section_74(None, figures=False, quick=True, progress=False)
    assert sec.numbers["skipped"] and "Skipped" in sec.notes[0]


def test_run_reproduce_writes_report(tmp_path):
    lines = []
    res = R.run_reproduce("7.1", out_dir=str(tmp_path), out=lines.append, progress=False)
    report = open(tmp_path / "report.md").read()
    for v in ("52.2", "52.23", "66.7", "66.68", "17.8", "17.74", "rel. diff."):
        assert v in report
    names = {os.path.basename(f) for f in res["files"]}
    assert {"7.1_circle.csv", "7.1_fig11_circle.png", "report.md"} <= names
    assert "Acceleration on the circle" in "\n".join(lines)
    with pytest.raises(ValueError, match="`section` must be one of"):
        R.run_reproduce("7.9", out_dir=None)


def test_progress_counter(capsys):
    bar = R._Progress(3, "x", enabled=True)
    bar.update()
    bar.close()
    R._Progress(3, "y", enabled=False).update()


def test_section_8_unrolled_quick():
    _check_section_8(10)


@pytest.mark.slow
def test_section_8_unrolled_30_sets():
    _check_section_8(30)


def _check_section_8(n_sets):
    from manifit.apps.reproduce import section_unrolled

    sec = section_unrolled(None, n_sets=n_sets)
    circle = sec.numbers["circle"]
    assert abs(circle[("circle S^1", "unrolled")] - 17.74) < 0.01
    assert abs(circle[("equator of S^2", "unrolled")] - 17.74) < 0.01
    assert abs(circle[("circle S^1", "blend")] - 66.7) < 0.05
    for ratio, acc in sec.numbers["regression"]:
        assert ratio < 1.0 and acc < 1e-9
    assert sec.numbers["ratio_73"] < 1.0 and sec.numbers["lower_73"] >= 0.9
