"""The notebooks of examples/notebooks/ run from top to bottom in a Jupyter kernel (nbclient,
as `jupyter nbconvert --execute` does) against the module being tested, and show what their
text says: images, and the figures they print (issue 25)."""

import base64
import os
import pathlib

import nbclient
import nbformat
import numpy as np
import pytest

import strata


def execute(source_dir: pathlib.Path, name: str, folder: pathlib.Path):
    notebook = nbformat.read(source_dir / "examples" / "notebooks" / f"{name}.ipynb",
                             as_version=4)
    env = dict(os.environ, PYDEVD_DISABLE_FILE_VALIDATION="1")
    client = nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(folder)}})
    old = os.environ.copy()
    os.environ.update(env)  # the kernel inherits PYTHONPATH: the module under test
    try:
        client.execute()
    finally:
        os.environ.clear()
        os.environ.update(old)
    outputs = [o for c in notebook.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    images = [base64.b64decode(o["data"]["image/png"]) for o in outputs
              if "image/png" in o.get("data", {})]
    return text, images


def decoded(png: bytes, folder: pathlib.Path) -> np.ndarray:
    file = folder / "shown.png"
    file.write_bytes(png)
    return strata.read_image(file).to_srgb8()


@pytest.mark.parametrize("name", ["heart", "protein", "numpy_volume"])
def test_the_notebook_runs_and_shows_images(source_dir, tmp_path, name):
    text, images = execute(source_dir, name, tmp_path)
    assert len(images) >= 2
    for png in images:
        pixels = decoded(png, tmp_path)
        # Not one colour: something was rendered (or plotted) on the background.
        assert len(np.unique(pixels.reshape(-1, 4), axis=0)) > 50
    if name == "heart":
        assert "ran again: ['vesselLook', 'collect', 'compose', 'legend', 'heart']" in text
        assert "frames: 4 strip: (150, 800, 4)" in text
        assert (tmp_path / "out" / "heart.png").is_file()
    elif name == "protein":
        assert "2482 atoms, net charge +1.00 e" in text
        assert "potential along the line:" in text
    else:
        lit = float(text.split("lit: ")[1].split()[0])
        assert lit > 0.2, "the framed torus fills much of the view"
