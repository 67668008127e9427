"""The network API: every property type set and read back, errors, help, links, threads."""

import pathlib
import pydoc
import threading
import time

import numpy as np
import pytest

import strata


def all_properties():
    for type_name in strata.processors():
        for p in strata.describe(type_name).get("properties", []):
            yield type_name, p


def test_processors_are_listed_with_their_help():
    types = strata.processors()
    assert "FragmentCollector" in types and types == sorted(types)
    info = strata.describe("MeshAppearance")
    assert info["category"] == "Geometry"
    net = strata.Network()
    look = net.add("MeshAppearance", "look")
    text = pydoc.render_doc(look)
    assert info["help"] in text
    opacity_help = next(p["help"] for p in info["properties"] if p["identifier"] == "opacity")
    assert opacity_help in text
    assert opacity_help in type(look).opacity.__doc__
    assert "opacity" in dir(look)


def test_an_unknown_type_is_explained_and_errors_are_strata_errors():
    with pytest.raises(strata.Error) as raised:
        strata.describe("MeshAppearence")
    assert str(raised.value).startswith("unknown processor type 'MeshAppearence' (did you mean: "
                                        "MeshAppearance?)"), raised.value
    assert type(raised.value).__module__ == "strata" and type(raised.value).__name__ == "Error"
    assert "strata.Error: unknown processor type" in "".join(
        __import__("traceback").format_exception_only(raised.type, raised.value))


def test_every_property_type_round_trips():
    seen = set()
    for type_name, p in all_properties():
        net = strata.Network()
        proc = net.add(type_name, "p")
        name, kind = p["identifier"], p["type"]
        seen.add(kind)
        value = proc[name]
        proc[name] = value
        assert proc[name] == value, (type_name, name)
        if "min" in p:
            for bound in (p["min"], p["max"]):
                expected = tuple(bound) if isinstance(bound, list) else bound
                proc[name] = np.array(bound) if isinstance(bound, list) else bound
                assert proc[name] == expected, (type_name, name, bound)
        for option in p.get("options", []):
            proc[name] = option
            assert proc[name] == option
        if kind == "bool":
            proc[name] = not value
            assert proc[name] == (not value)
        proc.reset(name)
        # add() turns a camera-less collector's fit on; reset gives the property's default.
        framing = (type_name, name) == ("FragmentCollector", "fit")
        assert proc[name] == (False if framing else value), (type_name, name)
    assert {"bool", "int", "float", "string", "option", "file", "vec3", "vec4", "ivec2", "ivec3",
            "camera", "transferFunction", "floatList"} <= seen, seen


def test_structured_values():
    net = strata.Network()
    look = net.add("VolumeAppearance", "look")
    look.transferFunction = np.array([[0.0, 1, 0, 0, 0], [1.0, 0, 0, 1, 1]])
    assert look.transferFunction["points"] == [(0.0, 1.0, 0.0, 0.0, 0.0),
                                               (1.0, 0.0, 0.0, 1.0, 1.0)]
    assert look.transferFunction["range"] == (0.0, 1.0)
    collect = net.add("FragmentCollector", "collect")
    collect.camera = {"from": (1.0, 2.0, 3.0)}  # the other keys keep their values
    camera = collect.camera
    assert camera["from"] == (1.0, 2.0, 3.0) and camera["to"] == (0.0, 0.0, 0.0)
    collect.size = np.array([64, 48])
    assert collect.size == (64, 48)
    iso = net.add("IsoSurface", "iso")
    iso.moreIsoValues = [0.5, 1.5]
    assert iso.moreIsoValues == [0.5, 1.5]


def test_wrong_values_raise_with_the_engine_message():
    net = strata.Network()
    look = net.add("MeshAppearance", "look")
    with pytest.raises(strata.PropertyError, match=r'^look\.opacity: expected a number, got'):
        look.opacity = "high"
    with pytest.raises(strata.PropertyError, match=r"^look\.opacity: 1\.5 is out of range \[0, 1\]"):
        look.opacity = 1.5
    with pytest.raises(strata.PropertyError, match=r"look\.colorBy.*material, vertexColors, scalar"):
        look.colorBy = "rainbow"
    with pytest.raises(strata.PropertyError, match=r"look\.color"):
        look.color = (1.0, 2.0)
    with pytest.raises(strata.PropertyError, match="finite"):
        look.opacity = float("nan")
    with pytest.raises(ValueError):  # PropertyError is a ValueError too
        look.opacity = -1
    assert look.opacity == 1.0, "a refused value changes nothing"
    with pytest.raises(AttributeError, match="no property 'opacty'"):
        look.opacty = 0.5
    with pytest.raises(strata.Error, match="opacty"):
        look["opacty"]
    with pytest.raises(strata.Error, match=r"unknown processor type 'MeshApearance'.*MeshAppearance"):
        net.add("MeshApearance", "x")
    with pytest.raises(strata.PropertyError):
        net.add("MeshAppearance", "y", opacity=7)
    assert "y" not in net, "a failed add leaves nothing behind"
    with pytest.raises(strata.Error, match="look"):
        net.add("MeshAppearance", "look")
    net.add("VolumeSource", "src")
    with pytest.raises(strata.Error, match="Volume.*Mesh|Mesh.*Volume"):
        net.connect("src.volume", "look.input")
    with pytest.raises(strata.Error, match="nothere"):
        net["nothere"]


def test_links_remove_and_positions():
    net = strata.Network()
    a = net.add("MeshAppearance", "a")
    b = net.add("MeshAppearance", "b")
    net.link("a.opacity", "b.opacity")
    a.opacity = 0.3
    assert b.opacity == 0.3
    assert net.links == [("a.opacity", "b.opacity")]
    net.set_position("a", 10, 20)
    assert '"a": [10.0, 20.0]' in net.to_json() or '"a":[10.0,20.0]' in net.to_json()
    net.remove("b")
    assert list(net) == ["a"] and net.links == []


def test_data_from_python_cannot_be_saved(tmp_path):
    net = strata.Network()
    net.add_data("v", strata.Volume(np.zeros((2, 2, 2), np.float32)))
    with pytest.raises(strata.Error, match="'v' holds a Volume handed in from Python"):
        net.save(tmp_path / "x.json")
    assert not (tmp_path / "x.json").exists()


def test_load_errors_name_the_file(tmp_path):
    with pytest.raises(strata.Error, match="missing.json: workspace file not found"):
        strata.load(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"strata": 1, "processors": [{"id": "x", "type": "Nope"}]}')
    with pytest.raises(strata.Error, match=r"bad\.json.*Nope"):
        strata.load(bad)


def test_the_gil_is_released_while_rendering():
    net = strata.Network()
    values = np.random.default_rng(1).random((48, 48, 48), dtype=np.float32)
    net.add_data("noise", strata.Volume(values))
    net.add("VolumeAppearance", "look", samplingRate=4.0)
    net.add("FragmentCollector", "collect", size=(64, 64),
            camera={"from": (23.5, 23.5, 120.0), "to": (23.5, 23.5, 23.5)})
    net.add("HybridCompositor", "compose", terminationOpacity=1.0)
    net.connect("noise.volume", "look.input")
    net.connect("look.output", "compose.volumes")
    net.connect("collect.fragments", "compose.fragments")

    ticks = []
    running = threading.Event()
    done = threading.Event()

    def count():
        running.set()
        while not done.is_set():
            ticks.append(1)
            time.sleep(0)  # lets the GIL go at once

    # Order, not time: the compositor reports each of its 8 bands while it is known to be in
    # the middle of the render; between the first report and the last the engine resolved 7
    # bands in C++, and the other thread ticked meanwhile, which it could not with the GIL held.
    at_bands = []

    def follow(event):
        if event.get("stage") == "resolve":
            at_bands.append(len(ticks))

    counter = threading.Thread(target=count)
    counter.start()
    running.wait()
    try:
        net.run(progress=follow)
    finally:
        done.set()
        counter.join()
    assert len(at_bands) == 8
    assert at_bands[-1] > at_bands[0], at_bands


def test_runs_from_another_thread():
    net = strata.Network()
    net.add_data("square", strata.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]))
    net.add("FragmentCollector", "collect", size=(8, 8))
    net.add("HybridCompositor", "compose")
    net.connect("square.mesh", "collect.meshes")
    net.connect("collect.fragments", "compose.fragments")
    errors = []

    def render():
        try:
            net["collect"].size = (9, 9)
            net.run()
        except Exception as e:  # reported below
            errors.append(e)

    worker = threading.Thread(target=render)
    worker.start()
    worker.join()
    assert errors == []
    net["collect"].size = (10, 10)
    net.run()
    assert net.output("compose.image").shape == (10, 10)


def test_a_misspelt_property_gets_the_close_matches():
    net = strata.Network()
    look = net.add("MeshAppearance", "look")
    with pytest.raises(AttributeError, match=r"^look \(MeshAppearance\) has no property 'opacty' "
                                             r"\(did you mean: opacity\?\) \(properties: color, "):
        look.opacty
    with pytest.raises(AttributeError, match=r"'colour' \(did you mean: color, colorBy\?\)"):
        look.colour = (1.0, 1.0, 1.0)
    with pytest.raises(AttributeError, match=r"has no property 'zzz' \(properties: "):
        look.zzz
    assert not hasattr(look, "zzz") and hasattr(look, "opacity")


def writing_network() -> strata.Network:
    net = strata.Network()
    net.add_data("square", strata.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]))
    net.add("FragmentCollector", "collect", size=(8, 8))
    net.add("HybridCompositor", "compose")
    net.add("ImageWriter", "shot")
    net.connect("square.mesh", "collect.meshes")
    net.connect("collect.fragments", "compose.fragments")
    net.connect("compose.image", "shot.image")
    return net


def test_a_run_says_what_its_writers_wrote(tmp_path, monkeypatch, caplog):
    monkeypatch.chdir(tmp_path)
    caplog.set_level("INFO", logger="strata")
    net = writing_network()
    stats = net.run(progress=False)
    written = [pathlib.Path(p) for p in stats["written"]]
    assert [p.resolve() for p in written] == [tmp_path / "out" / "shot.png"]
    assert (tmp_path / "out" / "shot.png").is_file()
    # The first file in the folder nobody chose is a warning that names the folder.
    [first] = caplog.records
    assert first.levelname == "WARNING"
    assert "wrote" in first.getMessage() and str(tmp_path / "out") in first.getMessage()
    caplog.clear()
    net["compose"].background = (0.2, 0.3, 0.4, 1.0)
    assert net.run(progress=False)["written"] == stats["written"]
    assert [r.levelname for r in caplog.records] == ["INFO"]
    # A folder the user chose: where the files go, and no warning.
    caplog.clear()
    chosen = writing_network()
    chosen.output_directory = tmp_path / "mine"
    assert [pathlib.Path(p).resolve() for p in chosen.run(progress=False)["written"]] == [
        tmp_path / "mine" / "shot.png"]
    assert [r.levelname for r in caplog.records] == ["INFO"]
