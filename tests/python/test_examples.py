"""docs/python.md's example runs as written and draws what it says."""

import os
import subprocess
import sys

import pytest

import strata


def test_protein_potential_example(source_dir, tmp_path):
    pytest.importorskip("matplotlib")
    script = source_dir / "examples" / "python" / "protein_potential.py"
    done = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True,
                          text=True, timeout=600, env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, done.stderr
    assert "rendered 400x400" in done.stdout
    render = strata.read_image(tmp_path / "protein.png")
    assert render.shape == (400, 400) and render.color[..., :3].mean() > 0.05
    plot = strata.read_image(tmp_path / "potential_line.png")
    assert plot.width > 600 and plot.height > 300
