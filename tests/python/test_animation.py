"""Orbits, camera paths and sweeps from Python (issue 25): the generators give, frame for frame
and to the bit, the images `strata run --orbit/--path/--sweep` writes (one piece of code,
modules/data/animation.h, makes both cameras), their writers write the same files, and the
network is put back when the loop ends, also when it is left early."""

import json
import pathlib

import numpy as np
import pytest

import strata

SIZE = (40, 30)


def workspace(source_dir, tmp_path, paths=None) -> pathlib.Path:
    """mesh_opaque.json (found data: carotid_lumen.vtp is in the project's data), with
    camera paths added when given."""
    text = json.loads((source_dir / "workspaces" / "examples" / "mesh_opaque.json").read_text())
    if paths:
        text["cameraPaths"] = paths
    file = tmp_path / "scene.json"
    file.write_text(json.dumps(text))
    return file


def cli_frames(run_cli, file, out, *args):
    done = run_cli("run", file, "--size", f"{SIZE[0]}x{SIZE[1]}", "--set",
                   "mesh_opaque.format=exr", "--output", out, *args)
    assert done.returncode == 0, done.stderr
    return {p.name: strata.read_image(p) for p in sorted(out.glob("*.exr"))}


def loaded(file, out) -> strata.Network:
    net = strata.load(file)
    net["collect"].size = SIZE
    net["mesh_opaque"].format = "exr"
    net.output_directory = out
    return net


def test_orbit_gives_the_commands_frames(source_dir, tmp_path, run_cli):
    file = workspace(source_dir, tmp_path)
    expected = cli_frames(run_cli, file, tmp_path / "cli", "--orbit", "4")
    assert list(expected) == [f"mesh_opaque_{i:04d}.exr" for i in range(4)]
    net = loaded(file, tmp_path / "py")
    camera = net["collect"].camera
    images = list(net.orbit(4))
    assert len(images) == 4
    for image, (name, reference) in zip(images, expected.items()):
        np.testing.assert_array_equal(image.color, reference.color, err_msg=name)
        written = strata.read_image(tmp_path / "py" / name)
        np.testing.assert_array_equal(written.color, reference.color, err_msg=name)
    assert not np.array_equal(images[0].color, images[1].color)
    assert net["collect"].camera == camera and net["mesh_opaque"].frame == -1


def test_an_orbit_left_early_puts_the_network_back(source_dir, tmp_path):
    net = loaded(workspace(source_dir, tmp_path), tmp_path / "py")
    camera = net["collect"].camera
    for i, _ in enumerate(net.orbit(8, moving=True)):
        assert net["collect"].cameraMoving
        if i == 1:
            break
    assert net["collect"].camera == camera
    assert net["mesh_opaque"].frame == -1 and not net["collect"].cameraMoving
    with pytest.raises(strata.Error, match=r"orbit: frames 0 is outside \[1, 100000\]"):
        net.orbit(0)


def test_a_camera_path_gives_the_commands_frames(source_dir, tmp_path, run_cli):
    paths = {"swing": {"camera": "collect.camera", "frames": 3,
                       "keyframes": [{"from": [137.5, -45.0, 75.0], "to": [137.5, 104.0, 23.0],
                                      "up": [0.0, 0.0, 1.0]},
                                     {"from": [60.0, 20.0, 75.0], "to": [137.5, 104.0, 23.0],
                                      "up": [0.0, 0.0, 1.0]}],
                       "properties": {"look.color": [[0.85, 0.35, 0.3], [0.3, 0.35, 0.85]]}}}
    file = workspace(source_dir, tmp_path, paths)
    expected = cli_frames(run_cli, file, tmp_path / "cli", "--path", "swing")
    net = loaded(file, tmp_path / "py")
    color = net["look"].color
    images = list(net.camera_path("swing"))
    assert len(images) == len(expected) == 3
    for image, reference in zip(images, expected.values()):
        np.testing.assert_array_equal(image.color, reference.color)
    assert net["look"].color == color
    with pytest.raises(strata.Error, match=r"camera_path: 'swnig': the network has no such "
                                           r"camera path \(paths: swing\)"):
        net.camera_path("swnig")


def test_a_sweep_gives_the_commands_images(source_dir, tmp_path, run_cli):
    file = workspace(source_dir, tmp_path)
    expected = cli_frames(run_cli, file, tmp_path / "cli", "--sweep",
                          "compose.terminationOpacity=0.5,1.0")
    net = loaded(file, tmp_path / "py")
    original = net["compose"].terminationOpacity
    results = list(net.sweep("compose.terminationOpacity", [0.5, 1.0]))
    assert [v for v, _ in results] == [0.5, 1.0]
    for (_, image), reference in zip(results, expected.values()):
        np.testing.assert_array_equal(image.color, reference.color)
    # The same files as the command line's (modules/data/batch.h names both).
    assert sorted(p.name for p in (tmp_path / "py").glob("*.exr")) == list(expected) == [
        "mesh_opaque_compose.terminationOpacity=0.5.exr",
        "mesh_opaque_compose.terminationOpacity=1.0.exr"]
    assert net["compose"].terminationOpacity == original
    assert net["mesh_opaque"].suffix == ""


@pytest.mark.parametrize("values, message", [
    ([0.5, 7.0], r"sweep compose.terminationOpacity: .*7.*\(value '7.0'\)"),
    ([0.5, 0.5], r"sweep compose.terminationOpacity: the value '0.5' is given twice"),
    ([], r"sweep compose.terminationOpacity: no values to sweep"),
    ([0.5, float("nan")], r"sweep compose.terminationOpacity: expected finite numbers, got nan"),
    ([0.5, "high"], r"sweep compose.terminationOpacity: expected a number, got string \"high\" "
                    r"\(value 'high'\)"),
])
def test_a_sweep_checks_every_value_before_it_renders(source_dir, tmp_path, values, message):
    # As `strata run --sweep` does: one refused value, and nothing renders or is written.
    net = loaded(workspace(source_dir, tmp_path), tmp_path / "py")
    original = net["compose"].terminationOpacity
    with pytest.raises(strata.Error, match=message):
        next(net.sweep("compose.terminationOpacity", values))
    assert not (tmp_path / "py").exists() or not list((tmp_path / "py").iterdir())
    assert net["compose"].terminationOpacity == original
    assert net["mesh_opaque"].suffix == ""
