"""`strata edit`'s page in headless Chromium: every processor's panel, the graph's fit, colour
maps given as presets, histograms only for volumes, sliders that act while dragged, the render's
progress and cancel, the token out of the address bar, and a plain word when the server is gone.
The server's API itself is tested in test_editor.py, whose helpers this file shares."""

import json
import shutil
import threading
import time

import pytest

from test_editor import WORKSPACE, Editor, chromium, find, retry, screenshot, select_node, wait_for

# The console's errors the tests allow: none. A refused request (HTTP 4xx) logs one as well, so
# a test that expects one names it.
NO_ERRORS = ()


@pytest.fixture()
def browser():
    """Chromium at the 1280 x 720 a laptop shows, with its console log kept."""
    driver = chromium("1280,720", console_log=True)
    yield driver
    driver.quit()


def console_errors(driver, allowed=NO_ERRORS):
    """The console's errors (uncaught exceptions, failed loads) since the last call, less those
    whose message contains one of `allowed`."""
    return [e["message"] for e in driver.get_log("browser")
            if e["level"] == "SEVERE" and not any(a in e["message"] for a in allowed)]


def state_of(editor):
    status, state = editor.request("GET", "/api/state")
    assert status == 200, state
    return state


def value_of(state, path):
    node_id, identifier = path.split(".")
    node = next(n for n in state["nodes"] if n["id"] == node_id)
    return next(p for p in node["properties"] if p["identifier"] == identifier)["value"]


def node_ids(editor):
    return [n["id"] for n in state_of(editor)["nodes"]]


def add_from_palette(browser, editor, type_name):
    """Clicks the palette's entry; returns the new node's identifier."""
    before = set(node_ids(editor))
    retry(lambda: find(browser, f"#types .type[data-type='{type_name}']").click())
    added = wait_for(browser, lambda d: set(node_ids(editor)) - before)
    assert len(added) == 1, added
    return added.pop()


def panel_paths(browser):
    """The property paths the panel shows, read at once (the panel is rebuilt on changes)."""
    return browser.execute_script(
        "return [...document.querySelectorAll('#properties .prop')].map((e) => e.dataset.path)")


@pytest.fixture()
def empty_editor(strata_exe, source_dir, tmp_path):
    shutil.copy(source_dir / "data" / "carotid_lumen.vtp", tmp_path)
    e = Editor(strata_exe, tmp_path / "new.json")
    yield e
    e.stop()


@pytest.fixture()
def scene_editor(strata_exe, source_dir, tmp_path):
    """test_editor's small mesh scene: a source, a look, a collector, a compositor, a writer."""
    shutil.copy(source_dir / "data" / "carotid_lumen.vtp", tmp_path)
    workspace = tmp_path / "scene.json"
    workspace.write_text(json.dumps(WORKSPACE))
    e = Editor(strata_exe, workspace)
    yield e
    e.stop()


def heart_editor(strata_exe, source_dir, tmp_path, size, samples=None):
    """The shipped heart workspace at another size, in a folder of its own. Its data,
    '../data/carotid.vtk', are found in the source tree's data/ (on the data search path); a
    copy beside the workspace's folder would be outside it, and refused."""
    (tmp_path / "workspaces").mkdir()
    heart = json.loads((source_dir / "workspaces" / "heart.json").read_text())
    for p in heart["processors"]:
        if p["id"] == "collect":
            p["properties"]["size"] = list(size)
            if samples is not None:
                p["properties"]["samples"] = samples
    workspace = tmp_path / "workspaces" / "heart.json"
    workspace.write_text(json.dumps(heart))
    return Editor(strata_exe, workspace)


def test_every_processor_types_panel_renders(empty_editor, browser, run_cli):
    ran = run_cli("info", "--json")
    assert ran.returncode == 0, ran.stderr
    types = json.loads(ran.stdout)["processors"]
    assert len(types) > 10
    browser.get(empty_editor.page)
    wait_for(browser, lambda d: d.find_elements("css selector", "#types .type"))
    for description in types:
        type_name = description["type"]
        node_id = add_from_palette(browser, empty_editor, type_name)
        # Selected, and its panel has one editor per property, in order.
        wait_for(browser, lambda d: d.find_elements("css selector", "#properties h3") and
                 d.find_element("css selector", "#properties h3").text.startswith(node_id + " "))
        expected = [f"{node_id}.{p['identifier']}" for p in description["properties"]]
        wait_for(browser, lambda d: panel_paths(d) == expected)
        assert browser.find_elements(
            "css selector", f"g.node.selected[data-id='{node_id}']"), type_name
        assert console_errors(browser) == [], type_name
        status, body = empty_editor.request("POST", "/api/edit", {"op": "remove",
                                                                  "ids": [node_id]})
        assert status == 200, body
        wait_for(browser, lambda d: not d.find_elements("css selector", "g.node"))


# Holds back the answer to the next GET /api/state until window.releaseState() is called; from
# then on records, for every state the page is given to show, its change number and the number
# of the state shown after it.
HOLD_NEXT_STATE = """
const original = window.fetch;
window.holdState = true;
window.fetch = async (path, options) => {
  const response = await original(path, options);
  if (!window.holdState || !String(path).startsWith("/api/state")) return response;
  window.holdState = false;
  const text = await response.text();
  window.heldChange = JSON.parse(text).change;
  await new Promise((resolve) => { window.releaseState = () => { window.given = []; resolve(); }; });
  return new Response(text, {status: response.status, headers: response.headers});
};
const originalShow = window.show;
window.given = [];
window.show = (next) => { originalShow(next); window.given.push([next.change, state.change]); };
"""


def test_a_state_answered_late_does_not_bring_back_a_removed_node(empty_editor, browser):
    # Each change event starts a refresh, and their answers can arrive out of order (a render
    # publishes many changes). An answer older than the state shown must not replace it.
    browser.get(empty_editor.page)
    wait_for(browser, lambda d: d.find_elements("css selector", "#types .type"))
    status, _ = empty_editor.request("POST", "/api/edit", {"op": "add", "type": "MeshSource",
                                                           "x": 10, "y": 20})
    assert status == 200
    wait_for(browser, lambda d: d.find_elements("css selector", "g.node[data-id='meshSource1']"))
    browser.execute_script(HOLD_NEXT_STATE)
    # A change that keeps the node: the page's refresh gets the state and is held.
    status, _ = empty_editor.request("POST", "/api/edit", {"op": "move",
                                                           "positions": {"meshSource1": [40, 50]}})
    assert status == 200
    wait_for(browser, lambda d: d.execute_script("return typeof window.releaseState") ==
             "function")
    status, _ = empty_editor.request("POST", "/api/edit", {"op": "remove",
                                                           "ids": ["meshSource1"]})
    assert status == 200
    wait_for(browser, lambda d: not d.find_elements("css selector", "g.node"))
    held = browser.execute_script("return window.heldChange")
    assert held < state_of(empty_editor)["change"]
    browser.execute_script("window.releaseState()")
    # The page is given the held answer, and keeps the newer state it shows.
    given = wait_for(browser, lambda d: [shown for change, shown in d.execute_script(
        "return window.given") if change == held])
    assert given[0] > held, given
    assert not browser.find_elements("css selector", "g.node")
    assert console_errors(browser) == []


@pytest.mark.parametrize("name", ["heart_tubes", "vessel_flow", "protein"])
def test_the_shipped_workspaces_colour_maps_show_as_presets(strata_exe, browser, source_dir,
                                                            tmp_path, name):
    # Each names colour maps; a small image keeps the renders that loading starts short.
    (tmp_path / "workspaces").mkdir()
    scene = json.loads((source_dir / "workspaces" / f"{name}.json").read_text())
    for p in scene["processors"]:
        if p["type"] == "FragmentCollector":
            p["properties"].update(size=[64, 64], samples=1)
    workspace = tmp_path / "workspaces" / f"{name}.json"
    workspace.write_text(json.dumps(scene))
    editor = Editor(strata_exe, workspace)
    try:
        browser.get(editor.page)
        nodes = state_of(editor)["nodes"]
        wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == len(nodes))
        presets = 0
        for node in nodes:
            select_node(browser, node["id"])
            expected = [f"{node['id']}.{p['identifier']}" for p in node["properties"]]
            wait_for(browser, lambda d: panel_paths(d) == expected)
            for p in node["properties"]:
                if p["type"] == "transferFunction" and "preset" in p["value"]:
                    chooser = preset_editor(node["id"], p["identifier"]) + " select.preset"
                    assert (chosen(browser, chooser) or [None])[0] == p["value"]["preset"], p
                    presets += 1
        assert presets >= 2
        assert console_errors(browser) == []
    finally:
        assert editor.stop() == 0


NODES_OUTSIDE = """
const view = document.getElementById('graph').getBoundingClientRect();
return [...document.querySelectorAll('g.node')].filter((g) => {
  const r = g.getBoundingClientRect();
  return r.left < view.left || r.top < view.top || r.right > view.right || r.bottom > view.bottom;
}).map((g) => g.dataset.id);
"""


def pan_graph(browser, dx, dy):
    """Drags the graph's background (its top left corner, which the fit leaves empty)."""
    from selenium.webdriver.common.action_chains import ActionChains

    graph = find(browser, "#graph")
    size = graph.size
    assert browser.execute_script(
        "const r = arguments[0].getBoundingClientRect();"
        "return document.elementFromPoint(r.left + 5, r.top + 5) === arguments[0];", graph)
    ActionChains(browser).move_to_element_with_offset(
        graph, -size["width"] // 2 + 5, -size["height"] // 2 + 5).click_and_hold().move_by_offset(
            dx, dy).release().perform()


def test_the_whole_heart_graph_is_visible_and_fit_graph_brings_it_back(strata_exe, browser,
                                                                       source_dir, tmp_path):
    editor = heart_editor(strata_exe, source_dir, tmp_path, (160, 120))
    try:
        browser.get(editor.page)
        wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == 11)
        assert browser.execute_script("return innerWidth") == 1280
        assert browser.execute_script(NODES_OUTSIDE) == []
        screenshot(browser, "heart_graph_fitted")

        pan_graph(browser, 500, 300)
        wait_for(browser, lambda d: d.execute_script(NODES_OUTSIDE), timeout=5)
        find(browser, "#fitGraph").click()
        assert browser.execute_script(NODES_OUTSIDE) == []

        # The F key, while the graph has the focus (the pan gave it).
        pan_graph(browser, 400, 300)
        wait_for(browser, lambda d: d.execute_script(NODES_OUTSIDE), timeout=5)
        find(browser, "#graph").send_keys("f")
        assert browser.execute_script(NODES_OUTSIDE) == []
        assert console_errors(browser) == []
    finally:
        assert editor.stop() == 0


def preset_editor(node_id, identifier):
    return f".prop[data-path='{node_id}.{identifier}'] .tf"


def chosen(browser, selector):
    """A select's chosen option and its options' values, read at once (the panel is rebuilt
    when the state changes)."""
    return browser.execute_script(
        "const s = document.querySelector(arguments[0]);"
        "return s && [s.value, [...s.options].map((o) => o.value)];", selector)


def test_a_preset_colour_map_shows_and_edits_as_a_preset(empty_editor, browser):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.support.ui import Select

    from test_editor import type_into

    browser.get(empty_editor.page)
    wait_for(browser, lambda d: d.find_elements("css selector", "#types .type"))
    # The compositor's complexity map (magma by default), then a legend's (viridis).
    compose = add_from_palette(browser, empty_editor, "HybridCompositor")
    wait_for(browser, lambda d: (chosen(d, preset_editor(compose, "complexityMap") +
                                        " select.preset") or [None])[0] == "magma")
    legend = add_from_palette(browser, empty_editor, "ColorLegend")
    chooser = preset_editor(legend, "colorMap") + " select.preset"
    path = f"{legend}.colorMap"
    assert value_of(state_of(empty_editor), path) == {"preset": "viridis", "range": [0.0, 1.0]}
    assert wait_for(browser, lambda d: chosen(d, chooser)) == [
        "viridis", ["viridis", "magma", "coolWarm", "grey", "electrostatics", "points"]]
    screenshot(browser, "editor_preset_colour_map")

    # Another map: a preset value, the range kept.
    retry(lambda: Select(find(browser, chooser)).select_by_value("coolWarm"))
    wait_for(browser, lambda d: value_of(state_of(empty_editor), path) == {
        "preset": "coolWarm", "range": [0.0, 1.0]})
    # Its range, in its fields.
    type_into(browser, preset_editor(legend, "colorMap") + " input.rangeHigh", 4)
    wait_for(browser, lambda d: value_of(state_of(empty_editor), path) == {
        "preset": "coolWarm", "range": [0.0, 4.0]})

    # Its opacity: a double-click on the canvas adds a point; one point holds everywhere. (A
    # double-click whose two clicks straddle a rebuild of the panel is none: try again.)
    def double_click_the_canvas():
        canvas = find(browser, preset_editor(legend, "colorMap") + " canvas")
        browser.execute_script("arguments[0].scrollIntoView({block: 'center'});", canvas)
        ActionChains(browser).move_to_element(canvas).double_click().perform()

    for attempt in range(5):
        retry(double_click_the_canvas)
        try:
            wait_for(browser, lambda d: "alpha" in value_of(state_of(empty_editor), path), 3)
            break
        except Exception:
            if attempt == 4:
                raise
    value = value_of(state_of(empty_editor), path)
    assert value["preset"] == "coolWarm" and len(value["alpha"]) == 1, value
    assert 0.2 < value["alpha"][0][1] < 0.8, value  # the canvas's middle

    # Turned into points to edit one by one; a point list shows as one.
    retry(lambda: Select(find(browser, chooser)).select_by_value("points"))
    wait_for(browser, lambda d: "points" in value_of(state_of(empty_editor), path))
    value = value_of(state_of(empty_editor), path)
    assert value["range"] == [0.0, 4.0] and len(value["points"]) >= 9, value
    assert value["points"][0][1:4] == pytest.approx([0.043, 0.073, 0.528], abs=1e-3)
    wait_for(browser, lambda d: chosen(d, chooser) == ["points", [
        "viridis", "magma", "coolWarm", "grey", "electrostatics", "points"]])
    assert console_errors(browser) == []


def histogram_requests(browser):
    return browser.execute_script(
        "return performance.getEntriesByType('resource').map((e) => e.name)"
        ".filter((n) => n.includes('/api/histogram'))")


def test_only_a_volume_colour_map_asks_for_a_histogram(scene_editor, browser):
    browser.get(scene_editor.page)
    wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == 5)
    browser.execute_script("performance.setResourceTimingBufferSize(100000)")
    # The mesh's colour map, the compositor's complexity map: no histogram.
    select_node(browser, "look")
    wait_for(browser, lambda d: d.find_elements("css selector", preset_editor("look", "scalarMap")))
    select_node(browser, "compose")
    wait_for(browser, lambda d: d.find_elements(
        "css selector", preset_editor("compose", "complexityMap")))
    # A volume's: one, of the volume's port (it also shows that the count sees requests).
    for body in ({"op": "add", "type": "NoiseVolume", "id": "noise", "x": 20, "y": 400},
                 {"op": "add", "type": "VolumeAppearance", "id": "noiseLook", "x": 260, "y": 400},
                 {"op": "connect", "from": "noise.volume", "to": "noiseLook.input"}):
        status, answer = scene_editor.request("POST", "/api/edit", body)
        assert status == 200, answer
    wait_for(browser, lambda d: d.find_elements("css selector", "g.node[data-id='noiseLook']"))
    select_node(browser, "noiseLook")
    wait_for(browser, lambda d: histogram_requests(d))
    requests = histogram_requests(browser)
    assert len(requests) == 1 and "port=noise.volume" in requests[0], requests
    assert console_errors(browser) == []


RECORD_SETS = """
window.sentSets = [];
const fetchBefore = window.fetch;
window.fetch = (url, init) => {
  const body = init && init.body ? JSON.parse(init.body) : null;
  if (body && body.op === 'set') window.sentSets.push({ ...body, at: Date.now() });
  return fetchBefore(url, init);
};
"""


class Watch:
    """Asks the server for a property's value every 20 ms from another thread (the browser's
    actions block this one): [(milliseconds since the epoch, value)]."""

    def __init__(self, editor, path):
        self.seen, self.stopping = [], threading.Event()
        self.thread = threading.Thread(target=self.run, args=(editor, path))
        self.thread.start()

    def run(self, editor, path):
        while not self.stopping.wait(0.02):
            self.seen.append((time.time() * 1000, value_of(state_of(editor), path)))

    def stop(self):
        self.stopping.set()
        self.thread.join()
        return self.seen


def test_a_slider_acts_while_dragged_and_sets_the_still_value_on_release(scene_editor, browser):
    from selenium.webdriver.common.action_chains import ActionChains

    browser.get(scene_editor.page)
    wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == 5)
    select_node(browser, "look")
    slider = ".prop[data-path='look.opacity'] input[type=range]"
    wait_for(browser, lambda d: d.find_elements("css selector", slider))
    browser.execute_script(RECORD_SETS)
    assert value_of(state_of(scene_editor), "look.opacity") == 1.0
    width = find(browser, slider).size["width"]

    # Pressed near the right end, dragged left in two steps, held a while after each: one
    # chain of actions (chromedriver lets the button go between two).
    watch = Watch(scene_editor, "look.opacity")
    try:
        drag = ActionChains(browser).move_to_element_with_offset(find(browser, slider),
                                                                 width // 2 - 2, 0)
        drag.click_and_hold().move_by_offset(-width // 4, 0).pause(1.5)
        drag.move_by_offset(-width // 4, 0).pause(1.5).release().perform()
    finally:
        seen = watch.stop()
    wait_for(browser, lambda d: d.execute_script("return window.sentSets").pop().get(
        "dragging") is None, timeout=30)
    sets = browser.execute_script("return window.sentSets")
    final = sets[-1]
    dragging = [s for s in sets[:-1] if s["dragging"] is True]
    assert len(dragging) == len(sets) - 1 >= 2, sets
    assert all(s["path"] == "look.opacity" for s in sets), sets
    assert set(final) == {"op", "path", "value", "at"} and 0.2 < final["value"] < 0.8, final
    # The server had the dragged values before the release.
    during = {value for at, value in seen if at < final["at"]} - {1.0}
    assert len(during & {s["value"] for s in dragging}) >= 2, (during, dragging)
    wait_for(browser, lambda d: value_of(state_of(scene_editor), "look.opacity") == final["value"])
    assert float(find(browser, slider).get_attribute("value")) == pytest.approx(final["value"])
    assert console_errors(browser) == []


def test_cancel_a_render(strata_exe, browser, source_dir, tmp_path):
    editor = heart_editor(strata_exe, source_dir, tmp_path, (320, 240), samples=4)
    status = "#previewStatus"
    try:
        browser.get(editor.page)
        wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == 11)
        # The first render may be over before the page looks: a change starts another.
        if not browser.find_element("css selector", status).text.startswith("Rendering "):
            editor.wait_render(-1, timeout=300)
            assert editor.request("POST", "/api/edit", {"op": "set", "path": "vesselLook.opacity",
                                                        "value": 0.3})[0] == 200
        wait_for(browser, lambda d: d.find_element("css selector", status).text.startswith(
            "Rendering ") and d.find_elements("css selector", "g.node.running"), timeout=60)
        text = browser.find_element("css selector", status).text
        assert " of " in text and text.endswith(" s"), text
        running = state_of(editor)["preview"]["running"]
        assert running and 1 <= running["index"] <= running["count"], running
        # A save during the render answers at once: its answer still shows the render running.
        code, saved = editor.request("POST", "/api/save", {})
        assert code == 200 and not saved["dirty"], saved
        assert saved["preview"]["running"], "the save waited for the render"
        screenshot(browser, "editor_rendering")
        cancel = find(browser, "#cancelRender")
        assert cancel.is_displayed() and not find(browser, "#render").is_displayed()
        cancel.click()
        wait_for(browser, lambda d: d.find_element("css selector", status).text ==
                 "Render cancelled", timeout=60)
        assert state_of(editor)["preview"]["cancelled"] is True
        screenshot(browser, "editor_render_cancelled")
        assert not find(browser, "#cancelRender").is_displayed()
        number = state_of(editor)["preview"]["number"]
        find(browser, "#render").click()
        state = editor.wait_render(number, timeout=300)
        preview = state["preview"]
        assert not preview["cancelled"] and preview["error"] == "", preview
        wait_for(browser, lambda d: d.find_element("css selector", status).text == "" and
                 not d.find_element("css selector", "#render").is_displayed(), timeout=60)
        assert not browser.find_elements("css selector", "g.node.running")
        assert console_errors(browser) == []
    finally:
        assert editor.stop() == 0


def test_the_token_leaves_the_address_bar_and_a_reload_keeps_working(scene_editor, browser):
    browser.get(scene_editor.page)
    wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == 5)
    assert "token" not in browser.current_url
    assert browser.execute_script("return sessionStorage.getItem('strataToken')") == \
        scene_editor.token
    # No cookie carries it any more: a reload takes it from the tab's storage.
    browser.delete_all_cookies()
    browser.refresh()
    wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == 5)
    select_node(browser, "look")
    assert find(browser, "#message").text == ""
    assert console_errors(browser) == []


def test_a_stopped_server_is_named_not_failed_to_fetch(scene_editor, browser):
    browser.get(scene_editor.page)
    wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == 5)
    assert scene_editor.stop() == 0
    find(browser, "#save").click()
    wait_for(browser, lambda d: "cannot be reached" in find(d, "#message").get_attribute("title"),
             timeout=30)
    message = find(browser, "#message").get_attribute("title")
    assert "Failed to fetch" not in message and "Unsaved edits" in message, message


def test_switching_the_preview_50_times_keeps_the_server_up(scene_editor, browser):
    from selenium.webdriver.support.ui import Select

    browser.get(scene_editor.page)
    wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == 5)
    ports = retry(lambda: [o.get_attribute("value") for o in
                           Select(find(browser, "#previewPort")).options])
    assert "compose.image" in ports and "compose.depthComplexity" in ports, ports
    for i in range(50):
        port = "compose.depthComplexity" if i % 2 == 0 else "compose.image"
        browser.execute_script(
            "const s = document.getElementById('previewPort'); s.value = arguments[0];"
            "s.dispatchEvent(new Event('change'));", port)
        wait_for(browser, lambda d: state_of(scene_editor)["preview"]["port"] == port)
    assert scene_editor.process.poll() is None, "the server died"
    state = scene_editor.wait_render(-1)
    assert state["preview"]["port"] == "compose.image" and state["preview"]["error"] == ""
    assert console_errors(browser) == []
