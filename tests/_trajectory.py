"""A realistic pose trajectory fixture: a hand-held camera, as a TUM file writes it.

150 poses at 30 Hz (5 s): the translation is a slow sweep with a walking bob,
the attitude a pan with tilt and roll wobbles, both smooth (a few sinusoids
between 0.1 and 2 Hz, amplitudes of hand-held motion: decimetres, a few tenths
of a radian), with motion-capture noise (0.2 mm, 0.2 mrad) and the four decimals
of the TUM RGB-D ground-truth files (``t tx ty tz qx qy qz qw``, Unix stamps).
Deterministic: the same text on every machine.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["handheld_tum", "parse_tum"]


def handheld_tum(n=150, rate=30.0, seed=20110505):
    """The TUM text of the fixture (header comments, then one pose a line)."""
    rng = np.random.default_rng(seed)
    t = 1305031098.6659 + np.arange(n) / rate
    s = np.arange(n) / rate
    pos = np.stack([0.35 * np.sin(2 * np.pi * 0.11 * s + 0.4) + 0.08 * s,
                    0.20 * np.sin(2 * np.pi * 0.23 * s + 1.1) + 0.015 * np.sin(2 * np.pi * 1.8 * s),
                    1.40 + 0.10 * np.cos(2 * np.pi * 0.17 * s) + 0.01 * np.sin(2 * np.pi * 1.8 * s
                                                                              + 0.5)], -1)
    angles = np.stack([0.9 * np.sin(2 * np.pi * 0.09 * s) + 0.25 * s,          # pan
                       0.25 * np.sin(2 * np.pi * 0.31 * s + 0.7),             # tilt
                       0.08 * np.sin(2 * np.pi * 0.6 * s + 0.2)
                       + 0.01 * np.sin(2 * np.pi * 1.9 * s)], -1)             # roll
    rot = Rotation.from_euler("ZYX", angles) * Rotation.from_rotvec(2e-4 * rng.normal(size=(n, 3)))
    pos = pos + 2e-4 * rng.normal(size=pos.shape)
    q = rot.as_quat()
    q *= np.where(q[:, 3:] < 0, -1.0, 1.0)
    lines = ["# ground truth trajectory", "# timestamp tx ty tz qx qy qz qw"]
    for k in range(n):
        lines.append(f"{t[k]:.4f} " + " ".join(f"{v:.4f}" for v in pos[k]) + " "
                     + " ".join(f"{v:.4f}" for v in q[k]))
    return "\n".join(lines) + "\n"


def parse_tum(text):
    """``(t from 0, quaternions (x, y, z, w) normalised, translations)`` of TUM text."""
    a = np.array([[float(v) for v in line.split()] for line in text.splitlines()
                  if line.strip() and not line.startswith("#")])
    q = a[:, 4:8] / np.linalg.norm(a[:, 4:8], axis=1, keepdims=True)
    return a[:, 0] - a[0, 0], q, a[:, 1:4]
