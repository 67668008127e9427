"""The heart scene built node by node in Python against `strata run workspaces/heart.json`.

Both run the same engine on the same renderer, so the images must agree to the bit: the
compositor sorts every pixel's fragments, so the order in which the GPU stored them does not
reach the image. Compared in float (OpenEXR from the command, the image's own floats here),
and against the stored reference of the shipped heart (tests/regression/shipped/), which an
engine-against-engine comparison cannot replace: both sides would change together.
"""

import json

import numpy as np

import strata

SIZE = (160, 120)  # the regression reference's size; llvmpipe renders it in about a second


def build_heart(source_dir):
    net = strata.Network()
    # heart.json names its data relative to the workspaces folder.
    net.workspace_directory = source_dir / "workspaces"
    net.add("VolumeSource", "anatomy", file="../data/carotid.vtk", field="scalars")
    net.add("VolumeSource", "flow", file="../data/carotid.vtk", field="vectors")
    net.add("IsoSurface", "vessel", isoValue=190.0)
    net.add("MeshAppearance", "vesselLook", color=(0.6, 0.2, 0.2), opacity=0.4)
    # World units: blobs 2 data units across covering 15 % of the flow's box, streamlines 15
    # data units each way; contrast normalised (the default).
    net.add("NoiseVolume", "noise", type="halton", featureSize=2.0, coverage=0.15)
    net.add("LicVolume", "lic", integrator="rk4", length=15.0, kernel="hann", minSpeed=2.0,
            scale=2.0)
    look = net.add("VolumeAppearance", "licLook", scalar="x", samplingRate=2.0)
    look.transferFunction = {"range": (0.0, 1.0), "points": [
        (0.0, 1.0, 1.0, 1.0, 0.0), (0.55, 1.0, 0.9, 0.5, 0.0), (0.7, 1.0, 0.95, 0.6, 0.3),
        (0.85, 1.0, 1.0, 0.8, 0.8), (1.0, 1.0, 1.0, 0.95, 1.0)]}
    # Supersampled: a 2x2 grid of sub-samples per pixel, box filtered (docs/design.md).
    collect = net.add("FragmentCollector", "collect", samples=4, size=(800, 600))
    collect.camera = {"projection": "perspective", "from": (206.5, -4.0, 88.25),
                      "to": (137.5, 104.0, 23.0), "up": (0.0, 0.0, 1.0), "fovY": 30.0,
                      "near": 1.0, "far": 2000.0}
    net.add("HybridCompositor", "compose", background=np.array([0.05, 0.05, 0.07, 1.0]))
    net.add("ColorLegend", "legend", title="LIC intensity", units="normalised", ticks=5,
            length=0.3, triad=True)
    net.add("ImageWriter", "heart")
    for a, b in [("anatomy.volume", "vessel.volume"), ("vessel.mesh", "vesselLook.input"),
                 ("vesselLook.output", "collect.meshes"), ("flow.volume", "noise.box"),
                 ("flow.volume", "lic.vectors"),
                 ("noise.volume", "lic.noise"), ("lic.volume", "licLook.input"),
                 ("collect.fragments", "compose.fragments"), ("licLook.output", "compose.volumes"),
                 ("compose.image", "legend.input"), ("collect.fragments", "legend.camera"),
                 ("legend.image", "heart.image")]:
        net.connect(a, b)
    net.link("licLook.transferFunction", "legend.colorMap")
    return net


def test_built_network_saves_as_the_shipped_workspace(source_dir):
    built = build_heart(source_dir)
    shipped = strata.load(source_dir / "workspaces" / "heart.json")
    assert built.to_json() == shipped.to_json()


def test_image_matches_the_command(source_dir, run_cli, tmp_path):
    cli = run_cli("run", source_dir / "workspaces" / "heart.json", "--size",
                  f"{SIZE[0]}x{SIZE[1]}", "--set", "heart.format=exr", "--output", tmp_path / "cli")
    assert cli.returncode == 0, cli.stderr
    expected = strata.read_image(tmp_path / "cli" / "heart.exr")

    net = build_heart(source_dir)
    net["collect"].size = SIZE
    net.output_directory = tmp_path / "py"
    stats = net.run()
    assert [r["id"] for r in stats["ran"]][-1] == "heart"
    image = net.output("legend.image")  # the compositor's image with its legend drawn in
    assert image.shape == (SIZE[1], SIZE[0])
    assert image.color.dtype == np.float32 and image.color.shape == (SIZE[1], SIZE[0], 4)
    np.testing.assert_array_equal(image.color, expected.color)
    np.testing.assert_array_equal(image.depth, expected.depth)
    # The PNG the ImageWriter wrote from Python holds what to_srgb8 gives, every channel.
    png = strata.read_image(tmp_path / "py" / "heart.png")
    np.testing.assert_array_equal(png.to_srgb8(), image.to_srgb8())
    # And it is the stored reference, within the tolerance the regression test states.
    regression = source_dir / "tests" / "regression"
    case = next(c for c in json.loads((regression / "shipped.json").read_text())["cases"]
                if c["workspace"] == "heart.json")
    reference = strata.read_image(regression / "shipped" / "heart" / "heart_s4.png")
    difference = np.abs(reference.to_srgb8().astype(int) - png.to_srgb8().astype(int))
    assert difference.max() <= case["tolerance"]["max"]
    assert difference.mean() <= case["tolerance"]["mean"]


def test_only_invalid_processors_run_again(source_dir, tmp_path):
    net = build_heart(source_dir)
    net["collect"].size = SIZE
    net.output_directory = tmp_path
    net.run()
    assert all(p.is_valid for p in net.processors)
    net["vesselLook"].opacity = 0.3
    assert not net["vesselLook"].is_valid and net["lic"].is_valid
    ran = [r["id"] for r in net.run()["ran"]]
    assert ran == ["vesselLook", "collect", "compose", "legend", "heart"]
    assert net.run()["ran"] == []


def test_saved_from_python_runs_with_the_command(source_dir, run_cli, tmp_path):
    net = build_heart(source_dir)
    net["vesselLook"].opacity = 0.25
    carotid = str(source_dir / "data" / "carotid.vtk")
    net["anatomy"].file = carotid
    net["flow"].file = carotid
    saved = tmp_path / "saved.json"
    net.save(saved)
    assert saved.read_text() == net.to_json()
    checked = run_cli("validate", saved)
    assert checked.returncode == 0, checked.stderr
    ran = run_cli("run", saved, "--size", "48x36", "--output", tmp_path / "out")
    assert ran.returncode == 0, ran.stderr
    assert (tmp_path / "out" / "heart.png").stat().st_size > 0
    again = strata.load(saved)
    assert again["vesselLook"].opacity == 0.25
    assert again.to_json() == net.to_json()


def test_the_docs_node_by_node_example_is_framed(source_dir, tmp_path):
    # docs/python.md's example as printed (its size made small): the collector is given no
    # camera, so it frames the vessel; with the default camera at (0, 0, 5) it showed nothing.
    net = strata.Network()
    net.workspace_directory = source_dir / "workspaces"
    net.add("VolumeSource", "anatomy", file="../data/carotid.vtk", field="scalars")
    net.add("IsoSurface", "vessel", isoValue=190.0)
    net.add("MeshAppearance", "vesselLook", color=(0.6, 0.2, 0.2), opacity=0.4)
    net.add("FragmentCollector", "collect", size=(80, 60))
    net.add("HybridCompositor", "compose", background=(0.05, 0.05, 0.07, 1.0))
    net.connect("anatomy.volume", "vessel.volume")
    net.connect("vessel.mesh", "vesselLook.input")
    net.connect("vesselLook.output", "collect.meshes")
    net.connect("collect.fragments", "compose.fragments")
    assert net["collect"].fit
    net.run(progress=False)
    image = net.output("compose.image")
    background = np.array([0.05, 0.05, 0.07, 1.0], np.float32)
    covered = np.abs(image.color - background).max(axis=2) > 0.02
    assert covered.mean() > 0.1, "the vessel fills a good part of a framed view"
    rows, columns = np.nonzero(covered)
    # Framed: the vessel spans most of the view one way or the other, and the fit's margin
    # keeps it off at least one pair of opposite edges.
    assert np.ptp(rows) > 0.6 * 60 or np.ptp(columns) > 0.6 * 80
    assert not (covered[0].any() and covered[-1].any() and covered[:, 0].any()
                and covered[:, -1].any())
    # A camera the user sets is used as given: the framing add() turned on stops.
    net["collect"].camera = {"from": (0.0, 0.0, 5.0), "to": (0.0, 0.0, 0.0)}
    assert not net["collect"].fit
    net.save(tmp_path / "mine.json")
    assert '"fit"' not in (tmp_path / "mine.json").read_text()
