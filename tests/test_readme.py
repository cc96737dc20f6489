"""Every ```python block of README.md runs as written, as a script of its own."""

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
_BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def _blocks():
    text = README.read_text(encoding="utf-8")
    out = []
    for k, m in enumerate(_BLOCK.finditer(text)):
        code = m.group(1)
        line = text[:m.start()].count("\n") + 1
        marks = []
        if "dask" in code:
            marks.append(pytest.mark.skipif(
                importlib.util.find_spec("dask") is None
                or importlib.util.find_spec("distributed") is None,
                reason="needs dask[array,distributed] (the `dask` extra)"))
        if "matplotlib" in code or "manifit.plot" in code:
            marks.append(pytest.mark.skipif(importlib.util.find_spec("matplotlib") is None,
                                            reason="needs matplotlib"))
        out.append(pytest.param(code, id=f"README.md:{line}", marks=marks))
    return out


BLOCKS = _blocks()


def test_readme_has_python_blocks():
    assert len(BLOCKS) >= 2


@pytest.mark.parametrize("code", BLOCKS)
def test_readme_block_runs(code, tmp_path):
    script = tmp_path / "block.py"
    script.write_text(code, encoding="utf-8")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    env.setdefault("MPLBACKEND", "agg")
    proc = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", str(script)],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"README block failed:\n{code}\n--- stderr ---\n{proc.stderr}"
    for name in ("ManifitWarning", "CutLocusWarning", "AccuracyWarning", "RuntimeWarning"):
        assert name not in proc.stderr, proc.stderr
