"""Held-out error of the end conditions on pose trajectories (``bc_type``).

Each trajectory is cut into windows of 150 consecutive knots (after an optional
stride); every window is fitted on its even knots and scored on the odd knots
inside them, translation by the Euclidean spline (manifit on ``Euclidean(3)``
against SciPy's ``CubicSpline``), rotation on ``SO(3)`` (manifit's blend and
unrolled spline against SciPy's ``RotationSpline``), with natural and not-a-knot
ends.  The end conditions change the curve near the ends only, so the errors are
given over all odd knots and over the ten nearest each end.

    python experiments/boundary_conditions.py                       # the synthetic fixture
    python experiments/boundary_conditions.py groundtruth.txt ...   # TUM files
    python experiments/boundary_conditions.py data.csv --stride 20  # EuRoC ground truth

TUM files (``t tx ty tz qx qy qz qw``) are read by :func:`manifit.read_tum`;
EuRoC ground-truth CSVs (``#timestamp [ns], p_RS_R_x [m], ..., q_RS_w [], ...``)
by column position (nanoseconds, position, quaternion w first).  The synthetic
fixture (``tests/_trajectory.py``) is a hand-held camera, 150 poses at 30 Hz with
motion-capture noise, written with the four decimals of the TUM files.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

import manifit
from manifit.manifolds import SO, Euclidean

WINDOW = 150
EDGE = 10


def load(path):
    """``(t, Rotation, translation, velocity or None)`` of a TUM file or a EuRoC
    ground-truth CSV (whose velocity columns ``v_RS_R`` clamp the translation)."""
    if path.endswith(".csv"):
        a = np.loadtxt(path, delimiter=",", comments="#")
        t = (a[:, 0] - a[0, 0]) * 1e-9
        return t, Rotation.from_quat(a[:, [5, 6, 7, 4]]), a[:, 1:4], a[:, 8:11]
    traj = manifit.read_tum(path)
    return traj.t - traj.t[0], traj.rotation, traj.translation, None


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def score(t, rot, pos, vel=None):
    """Held-out errors of one window: dict name -> (all, edge) RMS."""
    fit, held = np.arange(0, len(t), 2), np.arange(1, len(t) - 1, 2)
    tf, th = t[fit], t[held]
    edge = np.r_[np.arange(EDGE), np.arange(len(held) - EDGE, len(held))]
    out = {}

    def add(name, err):
        out[name] = (rms(err), rms(err[edge]))

    for bc in ("natural", "not-a-knot"):
        cs = CubicSpline(tf, pos[fit], bc_type=bc)
        add(f"translation  CubicSpline {bc}", np.linalg.norm(cs(th) - pos[held], axis=1))
        curve = manifit.make_interp_spline(Euclidean(3), tf, pos[fit], bc_type=bc)
        add(f"translation  manifit     {bc}", np.linalg.norm(curve(th) - pos[held], axis=1))
    if vel is not None:
        ends = ((1, vel[fit[0]]), (1, vel[fit[-1]]))
        curve = manifit.make_interp_spline(Euclidean(3), tf, pos[fit], bc_type=ends)
        add("translation  manifit     clamped, v_RS_R", np.linalg.norm(curve(th) - pos[held],
                                                                       axis=1))
    truth = rot[held]
    add("rotation     RotationSpline", (RotationSpline(tf, rot[fit])(th).inv() * truth).magnitude())
    R = rot[fit].as_matrix()
    for method in ("blend", "unrolled"):
        for bc in ("natural", "not-a-knot"):
            curve = manifit.make_interp_spline(SO(3), tf, R, bc_type=bc, method=method)
            err = (Rotation.from_matrix(curve(th)).inv() * truth).magnitude()
            add(f"rotation     {method:8s}    {bc}", err)
    return out


def run(name, t, rot, pos, stride, windows, vel=None):
    t, rot, pos = t[::stride], rot[::stride], pos[::stride]
    vel = None if vel is None else vel[::stride]
    starts = np.linspace(0, len(t) - WINDOW, max(1, min(windows, len(t) // WINDOW))).astype(int)
    rows = {}
    for s in starts:
        sl = slice(s, s + WINDOW)
        for key, val in score(t[sl] - t[s], rot[sl], pos[sl],
                              None if vel is None else vel[sl]).items():
            rows.setdefault(key, []).append(val)
    h = np.median(np.diff(t))
    print(f"\n{name}: {len(starts)} window(s) of {WINDOW} knots, {h * 2:.3g} s between fitted "
          f"knots; RMS held-out error (translation in mm, rotation in mrad)")
    print(f"| {'fit':42s} | all odd knots | {EDGE} nearest each end |")
    print(f"|{'-' * 44}|---------------|-----------------------|")
    for key, vals in rows.items():
        a, e = np.mean(vals, axis=0) * 1e3
        print(f"| {key:42s} | {a:13.4f} | {e:21.4f} |")
    for kind in (("translation", "CubicSpline"), ("rotation", "blend"), ("rotation", "unrolled")):
        nat = np.mean(rows[_key(rows, kind, "natural")], axis=0)
        nak = np.mean(rows[_key(rows, kind, "not-a-knot")], axis=0)
        print(f"  {kind[0]} {kind[1]}: natural / not-a-knot = {nat[0] / nak[0]:.4f} (all), "
              f"{nat[1] / nak[1]:.4f} (ends)")
    return rows


def _key(rows, kind, bc):
    for key in rows:
        parts = key.split()
        if tuple(parts[:2]) == kind and parts[2:] == [bc]:
            return key
    raise KeyError(kind)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", help="TUM files or EuRoC ground-truth CSVs")
    ap.add_argument("--stride", type=int, default=1, help="take every stride-th pose")
    ap.add_argument("--windows", type=int, default=8, help="windows per file (at most)")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", manifit.CutLocusWarning)
    if not args.files:
        sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
        from _trajectory import handheld_tum, parse_tum

        t, q, p = parse_tum(handheld_tum())
        run("synthetic hand-held camera (tests/_trajectory.py)", t, Rotation.from_quat(q), p,
            1, 1)
    for path in args.files:
        t, rot, pos, vel = load(path)
        run(os.path.basename(path), t, rot, pos, args.stride, args.windows, vel)


if __name__ == "__main__":
    main()
