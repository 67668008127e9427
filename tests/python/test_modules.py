"""Plugin modules from Python: the example module (examples/plugin) loaded with
strata.load_module and its processor run on a numpy volume."""

import os

import numpy as np
import pytest

import strata


@pytest.fixture(scope="module")
def plugin():
    path = os.environ.get("STRATA_TEST_PLUGIN")
    if not path:
        pytest.skip("STRATA_TEST_PLUGIN (the example module) is not set")
    return path


def test_load_module_and_slice_a_numpy_volume(plugin):
    info = strata.load_module(plugin)
    assert info["name"] == "volume_slice" and "VolumeSlice" in info["processors"]
    assert info["strata_version"] == strata.__version__
    assert strata.load_module(plugin) == info, "loading again is harmless"
    assert any(m["name"] == "volume_slice" for m in strata.modules())
    assert "VolumeSlice" in strata.processors()

    # v = i + 10 j + 100 k on a 6 x 5 x 7 grid; the middle z slice is k = 3 exactly.
    k, j, i = np.meshgrid(np.arange(7), np.arange(5), np.arange(6), indexing="ij")
    values = (i + 10 * j + 100 * k).astype(np.float32)
    net = strata.Network()
    net.add_data("field", strata.Volume(values))
    net.add("VolumeSlice", "slice", axis="z", position=0.5)
    net.connect("field.volume", "slice.volume")
    net.run("slice")
    image = net["slice"].output()
    assert image.shape == (5, 6)
    # Without a style the slice is an opaque grey ramp over the value range; row 0 is the top,
    # so j grows upwards.
    expected = (values[3] - values.min()) / (values.max() - values.min())
    np.testing.assert_allclose(image.color[::-1, :, 0], expected, atol=1e-5)
    np.testing.assert_allclose(image.color[..., 3], 1.0)


def test_a_missing_module_is_an_error(tmp_path):
    with pytest.raises(strata.Error, match="module file not found"):
        strata.load_module(tmp_path / "nothere.so")
