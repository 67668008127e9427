"""Following and stopping a run from Python (issue 25): the progress callback, Ctrl-C, and an
exception from the callback. Each stop is checked by what it leaves: the run raised, the
processors after the stop are invalid, and the next run gives the image an uninterrupted run
gives, bit for bit."""

import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import strata


def small_scene() -> strata.Network:
    net = strata.Network()
    values = np.random.default_rng(3).random((24, 24, 24), dtype=np.float32)
    net.add_data("noise", strata.Volume(values))
    net.add("VolumeAppearance", "look", samplingRate=2.0)
    net.add("FragmentCollector", "collect", size=(40, 37),
            camera={"from": (11.5, 11.5, 80.0), "to": (11.5, 11.5, 11.5)})
    net.add("HybridCompositor", "compose")
    net.connect("noise.volume", "look.input")
    net.connect("look.output", "compose.volumes")
    net.connect("collect.fragments", "compose.fragments")
    return net


def reference_image() -> np.ndarray:
    net = small_scene()
    net.run(progress=False)
    return np.array(net.output("compose.image").color)


def test_the_callback_sees_every_processor_and_the_resolve_by_bands():
    net = small_scene()
    events = []
    net.run(progress=events.append)
    processors = [e["processor"] for e in events if "stage" not in e]
    assert sorted(processors[:3]) == ["collect", "look", "noise"]  # in the plan's order
    assert processors[3] == "compose"
    assert [e["index"] for e in events if "stage" not in e] == [1, 2, 3, 4]
    assert {e["count"] for e in events} == {4}
    bands = [e for e in events if "stage" in e]
    assert {(e["processor"], e["type"], e["stage"]) for e in bands} == {
        ("compose", "HybridCompositor", "resolve")}
    fractions = [e["fraction"] for e in bands]
    assert len(fractions) == 5  # 37 rows in work groups of 8
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    # Followed by bands or run in one pass, the image is the same.
    assert np.array_equal(net.output("compose.image").color, reference_image())


def test_an_exception_from_the_callback_stops_the_run_and_the_next_run_goes_on():
    net = small_scene()

    def stop(event):
        if event.get("stage") == "resolve" and event["fraction"] < 0.5:
            raise ValueError("enough")

    with pytest.raises(ValueError, match="enough"):
        net.run(progress=stop)
    assert net["collect"].is_valid and not net["compose"].is_valid
    stats = net.run(progress=False)
    assert [r["id"] for r in stats["ran"]] == ["compose"]  # what ran keeps its results
    assert np.array_equal(net.output("compose.image").color, reference_image())


def test_the_callback_cannot_run_or_change_a_network():
    net = small_scene()
    other = small_scene()
    refused = []

    def meddle(event):
        if event["processor"] != "compose" or "stage" in event:
            return
        for call in (lambda: other.run(), lambda: net["look"].set(samplingRate=1.0),
                     lambda: net.remove("look"), lambda: net.connect("noise.volume", "look.input")):
            with pytest.raises(strata.Error, match="not from a progress callback") as e:
                call()
            refused.append(str(e.value))

    net.run(progress=meddle)
    assert len(refused) == 4 and refused[0].startswith("run: not from a progress callback")
    assert np.array_equal(net.output("compose.image").color, reference_image())


def test_progress_must_be_a_callable_or_a_flag():
    with pytest.raises(TypeError, match="expected None, False or a callable, got str"):
        small_scene().run(progress="yes")


CHILD = textwrap.dedent("""
    import sys, time
    import numpy as np
    import strata

    net = strata.load(sys.argv[1])
    net.output_directory = sys.argv[2]

    def follow(event):
        if event["processor"] == "compose" and "stage" not in event:
            print("compose", flush=True)  # the parent sends SIGINT now

    try:
        net.run(progress=follow)
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted %.6f" % time.monotonic(), flush=True)
    print("valid", net["collect"].is_valid, net["compose"].is_valid, flush=True)
    net.run(progress=False)
    reference = strata.load(sys.argv[1])
    reference.output_directory = sys.argv[2]
    reference.run(progress=False)
    same = np.array_equal(net.output("compose.image").color,
                          reference.output("compose.image").color)
    print("rerun", same, flush=True)
""")


def test_ctrl_c_stops_a_long_render_inside_the_compositor(source_dir, tmp_path):
    # The heart at its own size: the compositor resolves 800 x 600 pixels with 4 samples in
    # about two seconds on llvmpipe, in 16 bands; SIGINT comes as it starts.
    heart = pathlib.Path(source_dir) / "workspaces" / "heart.json"
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    child = subprocess.Popen([sys.executable, str(script), str(heart), str(tmp_path / "out")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env=os.environ.copy())
    try:
        line = child.stdout.readline()
        assert line == "compose\n", (line, child.stderr.read())
        sent = time.monotonic()  # the clock the child reads; not asserted, the note reports it
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=300)
    finally:
        child.kill()
    lines = out.splitlines()
    assert child.returncode == 0, err
    assert lines[0].startswith("interrupted"), (out, err)
    print("SIGINT to KeyboardInterrupt: %.3f s" % (float(lines[0].split()[1]) - sent))
    # Stopped inside the compositor: what came before keeps its result, the compositor runs
    # again, and the image is the uninterrupted one.
    assert lines[1] == "valid True False"
    assert lines[2] == "rerun True"


def test_ctrl_c_stops_strata_run_between_frames(source_dir, strata_exe, tmp_path):
    # An orbit of the heart: SIGINT after the first frame is written stops the command at the
    # next safe point; it exits 130 saying where, and every file it wrote is whole.
    out = tmp_path / "out"
    command = subprocess.Popen(
        [strata_exe, "run", str(pathlib.Path(source_dir) / "workspaces" / "heart.json"),
         "--orbit", "200", "--size", "48x36", "--output", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = command.stdout.readline()
        assert line.startswith("wrote "), (line, command.stderr.read())
        command.send_signal(signal.SIGINT)
        rest, err = command.communicate(timeout=300)
    finally:
        command.kill()
    assert command.returncode == 130, err
    assert "strata: interrupted: the run was cancelled before processor '" in err
    assert " of 200 (" in err and " written)" in err
    written = sorted(out.glob("heart_*.png"))
    assert 1 <= len(written) < 200
    for png in written:
        assert strata.read_image(png).shape == (36, 48)
    assert not [p for p in out.iterdir() if p.name.startswith(".strata-")]
