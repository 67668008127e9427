"""`strata edit`: the server's API and security, and the page in a real browser (Debian's
Chromium, headless, through Selenium and chromedriver)."""

import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import time
import urllib.error
import urllib.request

import numpy as np
import pytest

import strata

WORKSPACE = {
    "strata": 1,
    "processors": [
        {"id": "mesh", "type": "MeshSource", "properties": {"file": "carotid_lumen.vtp"}},
        {"id": "look", "type": "MeshAppearance", "properties": {"color": [0.9, 0.4, 0.3]}},
        {"id": "collect", "type": "FragmentCollector", "properties": {
            "size": [96, 72],
            "camera": {"projection": "perspective", "from": [206.5, -4.0, 88.25],
                       "to": [137.5, 104.0, 23.0], "up": [0.0, 0.0, 1.0], "fovY": 30.0,
                       "near": 1.0, "far": 2000.0}}},
        {"id": "compose", "type": "HybridCompositor"},
        {"id": "final", "type": "ImageWriter"},
    ],
    "connections": [["mesh.mesh", "look.input"], ["look.output", "collect.meshes"],
                    ["collect.fragments", "compose.fragments"], ["compose.image", "final.image"]],
    "links": [],
}


class Editor:
    def __init__(self, exe, workspace, *extra, env=None):
        self.process = subprocess.Popen([exe, "edit", str(workspace), "--port", "0",
                                         "--no-browser", *extra],
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                        text=True, env=env)
        line = self.process.stdout.readline()
        match = re.search(r"(http://127\.0\.0\.1:(\d+))/\?token=([0-9a-f]+)", line)
        assert match, (line, self.process.stderr.read() if self.process.poll() is not None else "")
        self.url, self.port, self.token = match.group(1), int(match.group(2)), match.group(3)
        self.page = f"{self.url}/?token={self.token}"

    def request(self, method, path, body=None, headers=None, token=True):
        all_headers = {"Content-Type": "application/json"}
        if token:
            all_headers["X-Strata-Token"] = self.token
        all_headers.update(headers or {})
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.url + path, data=data, method=method,
                                     headers=all_headers)
        try:
            with urllib.request.urlopen(req, timeout=120) as response:
                payload = response.read()
                kind = response.headers.get("Content-Type", "")
                return response.status, (json.loads(payload) if "json" in kind else payload)
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read() or b"{}")

    def wait_render(self, after=-1, timeout=120):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            status, state = self.request("GET", "/api/state")
            preview = state["preview"]
            if preview["number"] > after and not preview["pending"]:
                return state
            time.sleep(0.05)
        raise AssertionError("no render")

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                raise
        return self.process.returncode


@pytest.fixture()
def workspace(tmp_path, source_dir):
    shutil.copy(source_dir / "data" / "carotid_lumen.vtp", tmp_path)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(WORKSPACE))
    return path


@pytest.fixture()
def editor(strata_exe, workspace):
    e = Editor(strata_exe, workspace)
    yield e
    e.stop()


def test_requests_need_the_token_and_our_host(editor):
    assert editor.request("GET", "/api/state")[0] == 200
    status, body = editor.request("GET", "/api/state", token=False)
    assert status == 403 and "token" in body["error"]
    status, body = editor.request("GET", "/api/state", headers={"X-Strata-Token": "0" * 32})
    assert status == 403
    # DNS rebinding: a page of evil.example resolving to 127.0.0.1.
    status, body = editor.request("GET", "/api/state", headers={"Host": f"evil.example:{editor.port}"})
    assert status == 403 and "Host" in body["error"]
    status, body = editor.request("POST", "/api/edit", {"op": "remove", "ids": ["look"]},
                                  headers={"Origin": "http://evil.example"})
    assert status == 403 and "origin" in body["error"]
    assert editor.request("GET", "/api/state")[1]["nodes"][1]["id"] == "look"


def test_bad_requests_get_a_message_and_change_nothing(editor, workspace):
    before = workspace.read_text()
    state_before = editor.request("GET", "/api/state")[1]["workspace"]
    cases = [
        ({"op": "add", "type": "NoSuchProcessor"}, 400, "unknown processor type 'NoSuchProcessor'"),
        ({"op": "connect", "from": "mesh.mesh", "to": "compose.fragments"}, 400, "FragmentList"),
        ({"op": "set", "path": "look.opacity", "value": 2}, 400, "out of range"),
        ({"op": "set", "path": "mesh.file", "value": "/etc/hostname"}, 400,
         "outside the data search path"),
        ({"op": "set", "path": "mesh.file", "value": "../../../../etc/hostname"}, 400,
         "outside the data search path"),
        ({"op": "remove", "ids": ["look", "ghost"]}, 400, "ghost"),
        ({"op": "bogus"}, 400, "unknown op 'bogus'"),
    ]
    for body, status, message in cases:
        got, answer = editor.request("POST", "/api/edit", body)
        assert got == status and message in answer["error"], (body, got, answer)
        assert "\n" not in answer["error"]
    got, answer = editor.request("POST", "/api/edit", {"op": "set", "path": "look.opacity",
                                                       "value": "x" * (2 << 20)})
    assert got == 413 and "larger than 1 MiB" in answer["error"]
    got, answer = editor.request("POST", "/api/save", {"name": "/tmp/elsewhere.json"})
    assert got == 400 and "workspace's folder" in answer["error"]
    assert editor.request("GET", "/api/state")[1]["workspace"] == state_before
    assert workspace.read_text() == before


def test_edits_undo_save_and_the_saved_file_renders_the_preview(editor, workspace, run_cli,
                                                                tmp_path):
    state = editor.wait_render()
    assert not state["dirty"] and state["preview"]["port"] == "compose.image"
    first = state["preview"]["number"]
    status, state = editor.request("POST", "/api/edit", {"op": "set", "path": "look.opacity",
                                                         "value": 0.5})
    assert status == 200 and state["dirty"] and state["canUndo"]
    # A refused value: the engine's message, nothing changed.
    status, body = editor.request("POST", "/api/edit", {"op": "set", "path": "look.opacity",
                                                        "value": 7})
    assert status == 400 and body["error"] == "look.opacity: 7 is out of range [0, 1]"
    status, body = editor.request("POST", "/api/edit", {"op": "connect", "from": "mesh.mesh",
                                                        "to": "compose.fragments"})
    assert status == 400 and "Mesh" in body["error"] and "FragmentList" in body["error"]
    state = editor.wait_render(first)
    look = next(n for n in state["nodes"] if n["id"] == "look")
    assert next(p for p in look["properties"] if p["identifier"] == "opacity")["value"] == 0.5
    assert look["milliseconds"] >= 0 and "error" not in look

    # Undo and redo.
    status, state = editor.request("POST", "/api/undo")
    assert not state["dirty"]
    status, state = editor.request("POST", "/api/redo")
    assert state["dirty"]

    # Save: the command line's format, byte for byte, and the same image.
    status, state = editor.request("POST", "/api/save", {})
    assert status == 200 and not state["dirty"]
    saved = strata.load(workspace)
    assert workspace.read_text() == saved.to_json()
    assert saved["look"].opacity == 0.5
    state = editor.wait_render(-1)
    status, png = editor.request("GET", "/api/preview.png")
    assert status == 200 and png[:4] == b"\x89PNG"
    (tmp_path / "preview.png").write_bytes(png)
    ran = run_cli("run", workspace, "--output", tmp_path / "out")
    assert ran.returncode == 0, ran.stderr
    np.testing.assert_array_equal(strata.read_image(tmp_path / "preview.png").color,
                                  strata.read_image(tmp_path / "out" / "final.png").color)

    # Save as: only a .json name in the workspace's folder.
    status, body = editor.request("POST", "/api/save", {"name": "../escape.json"})
    assert status == 400 and "workspace's folder" in body["error"]
    status, state = editor.request("POST", "/api/save", {"name": "copy.json"})
    assert status == 200 and (workspace.parent / "copy.json").exists()


def test_camera_drag_uses_early_discarding_and_release_renders_the_still(editor):
    editor.wait_render()
    status, state = editor.request("POST", "/api/camera", {"id": "collect", "action": "orbit",
                                                           "dx": 20, "dy": 0})
    collect = next(n for n in state["nodes"] if n["id"] == "collect")
    values = {p["identifier"]: p["value"] for p in collect["properties"]}
    assert values["cameraMoving"] is True
    assert values["camera"]["from"] != WORKSPACE["processors"][2]["properties"]["camera"]["from"]
    status, state = editor.request("POST", "/api/camera", {"id": "collect", "action": "release"})
    collect = next(n for n in state["nodes"] if n["id"] == "collect")
    assert {p["identifier"]: p["value"] for p in collect["properties"]}["cameraMoving"] is False
    status, state = editor.request("POST", "/api/undo")  # the whole drag is one step
    collect = next(n for n in state["nodes"] if n["id"] == "collect")
    camera = {p["identifier"]: p["value"] for p in collect["properties"]}["camera"]
    assert camera["from"] == WORKSPACE["processors"][2]["properties"]["camera"]["from"]


def test_fit_frames_the_data_from_the_current_direction(strata_exe, workspace):
    # A camera that looks past the vessel: nothing in view until the fit.
    scene = json.loads(workspace.read_text())
    scene["processors"][2]["properties"]["camera"] = {"from": [0.0, 0.0, 5.0], "to": [0.0, 0.0, 0.0]}
    workspace.write_text(json.dumps(scene))
    e = Editor(strata_exe, workspace)
    try:
        state = e.wait_render()
        compose = next(n for n in state["nodes"] if n["id"] == "compose")
        status, state = e.request("POST", "/api/camera", {"id": "collect", "action": "fit"})
        assert status == 200, state
        collect = next(n for n in state["nodes"] if n["id"] == "collect")
        values = {p["identifier"]: p["value"] for p in collect["properties"]}
        camera = values["camera"]
        assert values["fit"] is False and values["cameraMoving"] is False
        direction = np.subtract(camera["to"], camera["from"])
        assert np.allclose(direction / np.linalg.norm(direction), [0, 0, -1], atol=1e-9)
        # Looking down -z at the middle of the mesh's box (x 100 to 175, y 80 to 128).
        assert abs(camera["to"][0] - 137.5) < 1e-6 and abs(camera["to"][1] - 104.0) < 1e-6
        state = e.wait_render(state["preview"]["number"])
        status, png = e.request("GET", "/api/preview.png")
        assert status == 200
        pathlib.Path(workspace.parent / "fit.png").write_bytes(png)
        assert strata.read_image(workspace.parent / "fit.png").color[..., :3].max() > 0.1
        status, state = e.request("POST", "/api/undo")
        collect = next(n for n in state["nodes"] if n["id"] == "collect")
        assert {p["identifier"]: p["value"] for p in collect["properties"]}["camera"]["to"] == [0, 0, 0]
    finally:
        e.stop()


def test_a_new_workspace_and_files_from_the_search_path(strata_exe, tmp_path):
    shutil.copy(pathlib.Path(__file__).resolve().parents[2] / "data" / "carotid_lumen.vtp", tmp_path)
    e = Editor(strata_exe, tmp_path / "new.json")
    try:
        status, state = e.request("GET", "/api/state")
        assert state["nodes"] == []
        status, state = e.request("POST", "/api/edit", {"op": "add", "type": "MeshSource",
                                                         "x": 10, "y": 20})
        assert state["nodes"][0]["id"] == "meshSource1"
        status, files = e.request("GET", "/api/files?extensions=.vtp")
        assert any(f["name"] == "carotid_lumen.vtp" for f in files)
        status, state = e.request("POST", "/api/edit", {"op": "paste", "processors": [
            {"id": "meshSource1", "type": "MeshSource", "properties": {"file": "carotid_lumen.vtp"}}],
            "connections": []})
        assert [n["id"] for n in state["nodes"]] == ["meshSource1", "meshSource2"]
        status, state = e.request("POST", "/api/save", {})
        assert json.loads((tmp_path / "new.json").read_text())["processors"][1]["properties"] == {
            "file": "carotid_lumen.vtp"}
    finally:
        assert e.stop() == 0
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")], "a temporary file left"


# --- In the browser ---------------------------------------------------------------------------


def chromium(window="1400,900", console_log=False):
    """Headless Chromium through chromedriver (Debian's packages); skips when they are not
    installed. With `console_log` the page's console is kept for driver.get_log("browser")."""
    webdriver = pytest.importorskip("selenium.webdriver")
    if not shutil.which("chromedriver") or not os.path.exists("/usr/bin/chromium"):
        pytest.skip("Chromium and chromedriver are not installed")
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", f"--window-size={window}",
                 "--disable-dev-shm-usage"):
        options.add_argument(flag)
    if console_log:
        options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    from selenium.webdriver.chrome.service import Service

    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
    driver.set_script_timeout(60)
    return driver


@pytest.fixture()
def browser():
    driver = chromium()
    yield driver
    driver.quit()


def wait_for(driver, condition, timeout=60):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.05).until(condition)


def retry(action, attempts=50):
    """The page redraws the graph whenever the server's state changes (a render finished), so
    an element found a moment ago may have been replaced: find it again and retry."""
    from selenium.common.exceptions import StaleElementReferenceException

    for attempt in range(attempts):
        try:
            return action()
        except StaleElementReferenceException:
            if attempt == attempts - 1:
                raise
            time.sleep(0.1)


def test_the_page_edits_the_network(editor, browser, workspace, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    browser.get(editor.page)
    wait_for(browser, lambda d: len(d.find_elements(By.CSS_SELECTOR, "g.node")) == 5)
    # The preview shows the compositor's image.
    wait_for(browser, lambda d: d.find_element(By.ID, "preview").get_attribute("data-render"))
    wait_for(browser, lambda d: d.execute_script(
        "const i = document.getElementById('preview'); return i.complete && i.naturalWidth;") == 96)

    # The palette: search, add.
    browser.find_element(By.ID, "search").send_keys("iso")
    items = browser.find_elements(By.CSS_SELECTOR, "#types .type")
    assert [i.get_attribute("data-type") for i in items] == ["IsoSurface"]
    items[0].click()
    wait_for(browser, lambda d: len(d.find_elements(By.CSS_SELECTOR, "g.node")) == 6)
    assert editor.request("GET", "/api/state")[1]["nodes"][-1]["type"] == "IsoSurface"

    # Select a node; its properties; a rejected value shows the engine's message.
    retry(lambda: ActionChains(browser).move_to_element(browser.find_element(
        By.CSS_SELECTOR, "g.node[data-id='look'] rect.head")).click().perform())
    field = wait_for(browser, lambda d: d.find_element(
        By.CSS_SELECTOR, ".prop[data-path='look.opacity'] input[type=number]"))
    field.send_keys(Keys.CONTROL, "a")
    field.send_keys("3", Keys.TAB)
    error = wait_for(browser, lambda d: d.find_element(By.CSS_SELECTOR,
                                                       ".prop[data-path='look.opacity'] .error"))
    assert error.text == "look.opacity: 3 is out of range [0, 1]"
    field = browser.find_element(By.CSS_SELECTOR, ".prop[data-path='look.opacity'] input[type=number]")
    field.send_keys(Keys.CONTROL, "a")
    field.send_keys("0.25", Keys.TAB)
    wait_for(browser, lambda d: "●" in d.find_element(By.ID, "dirty").text)
    state = editor.request("GET", "/api/state")[1]
    look = next(n for n in state["nodes"] if n["id"] == "look")
    assert next(p for p in look["properties"] if p["identifier"] == "opacity")["value"] == 0.25

    # Disconnect by selecting the edge and pressing Delete, connect again by dragging.
    retry(lambda: ActionChains(browser).move_to_element(browser.find_element(
        By.CSS_SELECTOR, "path.edge[data-from='look.output']")).click().perform())
    browser.find_element(By.ID, "graph").send_keys(Keys.DELETE)
    wait_for(browser, lambda d: not d.find_elements(By.CSS_SELECTOR,
                                                    "path.edge[data-from='look.output']"))
    retry(lambda: ActionChains(browser).click_and_hold(browser.find_element(
        By.CSS_SELECTOR, "circle[data-port='look.output']")).move_to_element(browser.find_element(
            By.CSS_SELECTOR, "circle[data-port='collect.meshes']")).release().perform())
    wait_for(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "path.edge[data-from='look.output']"))

    # Orbit in the preview: the camera moves.
    before = editor.request("GET", "/api/state")[1]
    preview = browser.find_element(By.ID, "preview")
    ActionChains(browser).click_and_hold(preview).move_by_offset(40, 0).release().perform()
    def camera(state):
        collect = next(n for n in state["nodes"] if n["id"] == "collect")
        return next(p for p in collect["properties"] if p["identifier"] == "camera")["value"]
    wait_for(browser, lambda d: camera(editor.request("GET", "/api/state")[1]) != camera(before))

    # Undo from the keyboard, then save with the button.
    browser.find_element(By.ID, "graph").send_keys(Keys.CONTROL, "z")
    wait_for(browser, lambda d: camera(editor.request("GET", "/api/state")[1]) == camera(before))
    browser.find_element(By.ID, "save").click()
    wait_for(browser, lambda d: d.find_element(By.ID, "dirty").text == "")
    assert strata.load(workspace)["look"].opacity == 0.25


def test_the_page_links_properties(editor, browser, workspace):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    # A second appearance whose opacity the first one's drives.
    assert editor.request("POST", "/api/edit", {"op": "add", "type": "MeshAppearance",
                                                "id": "look2", "x": 300, "y": 40})[0] == 200
    browser.get(editor.page)
    wait_for(browser, lambda d: len(d.find_elements(By.CSS_SELECTOR, "g.node")) == 6)
    select_node(browser, "look")
    menu = wait_for(browser, lambda d: d.find_element(
        By.CSS_SELECTOR, ".prop[data-path='look.opacity'] select.linkTarget"))
    # Only properties of the same type (float) are offered, both ways, none of look's own.
    values = retry(lambda: [o.get_attribute("value") for o in Select(find(
        browser, ".prop[data-path='look.opacity'] select.linkTarget")).options])
    assert menu and "to:look2.opacity" in values and "from:look2.opacity" in values
    assert not any(v.split(":")[1].startswith("look.") for v in values if v)
    assert "to:look2.color" not in values
    retry(lambda: Select(find(browser, ".prop[data-path='look.opacity'] select.linkTarget"))
          .select_by_value("to:look2.opacity"))
    wait_for(browser, lambda d: d.find_elements(
        By.CSS_SELECTOR, "path.link[data-from='look.opacity'][data-to='look2.opacity']"))
    state = editor.request("GET", "/api/state")[1]
    assert state["workspace"]["links"] == [["look.opacity", "look2.opacity"]]
    # The link copies the value: set the source, the target follows.
    editor.request("POST", "/api/edit", {"op": "set", "path": "look.opacity", "value": 0.3})
    state = editor.request("GET", "/api/state")[1]
    look2 = next(n for n in state["nodes"] if n["id"] == "look2")
    assert next(p for p in look2["properties"] if p["identifier"] == "opacity")["value"] == 0.3
    # Listed under the property, and the same pair is no longer offered.
    wait_for(browser, lambda d: d.find_elements(
        By.CSS_SELECTOR, ".prop[data-path='look.opacity'] .links .link"))
    assert retry(lambda: find(browser, ".prop[data-path='look.opacity'] .links .link").text
                 ).startswith("→ look2.opacity")
    values = retry(lambda: [o.get_attribute("value") for o in Select(find(
        browser, ".prop[data-path='look.opacity'] select.linkTarget")).options])
    assert "to:look2.opacity" not in values and "from:look2.opacity" in values
    screenshot(browser, "editor_links")
    # Remove it with its button; undo brings it back.
    retry(lambda: find(browser, ".prop[data-path='look.opacity'] .links .unlink").click())
    wait_for(browser, lambda d: not d.find_elements(By.CSS_SELECTOR, "path.link"))
    assert editor.request("GET", "/api/state")[1]["workspace"]["links"] == []
    find(browser, "#undo").click()
    wait_for(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "path.link"))
    assert editor.request("GET", "/api/state")[1]["workspace"]["links"] == [
        ["look.opacity", "look2.opacity"]]


def screenshot(driver, name):
    """Kept as test output: <ctest's working folder>/screenshots/NAME.png."""
    folder = pathlib.Path(os.environ.get("STRATA_TEST_OUTPUT", ".")) / "screenshots"
    folder.mkdir(parents=True, exist_ok=True)
    driver.save_screenshot(str(folder / f"{name}.png"))


def preview_number(editor):
    return editor.request("GET", "/api/state")[1]["preview"]["number"]


def preview_pixels(editor, tmp_path, name):
    status, png = editor.request("GET", "/api/preview.png")
    assert status == 200
    (tmp_path / name).write_bytes(png)
    return strata.read_image(tmp_path / name).color


def find(browser, selector):
    from selenium.webdriver.common.by import By

    return browser.find_element(By.CSS_SELECTOR, selector)


def type_into(browser, selector, text, index=0):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    def act():
        field = browser.find_elements(By.CSS_SELECTOR, selector)[index]
        browser.execute_script("arguments[0].scrollIntoView({block: 'center'});", field)
        field.send_keys(Keys.CONTROL, "a")
        field.send_keys(str(text), Keys.TAB)

    retry(act)


def drag_connect(browser, source, target):
    from selenium.common.exceptions import StaleElementReferenceException
    from selenium.webdriver.common.action_chains import ActionChains

    def act():
        try:
            ActionChains(browser).click_and_hold(find(
                browser, f"circle[data-port='{source}']")).move_to_element(find(
                    browser, f"circle[data-port='{target}']")).release().perform()
        except StaleElementReferenceException:
            # The press may have happened before the target went stale: let the button go, or
            # every later try starts with the button still down (and fails the same way).
            ActionChains(browser).release().perform()
            raise

    retry(act)


def select_node(browser, node_id):
    from selenium.webdriver.common.action_chains import ActionChains

    retry(lambda: ActionChains(browser).move_to_element(find(
        browser, f"g.node[data-id='{node_id}'] rect.head")).click().perform())
    wait_for(browser, lambda d: d.find_elements("css selector", "#properties h3") and
             d.find_element("css selector", "#properties h3").text.startswith(node_id + " "))


def test_heart_in_the_browser(strata_exe, browser, source_dir, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    # The shipped heart workspace, smaller, in a copy of its folder layout.
    (tmp_path / "workspaces").mkdir()
    (tmp_path / "data").mkdir()
    shutil.copy(source_dir / "data" / "carotid.vtk", tmp_path / "data")
    heart = json.loads((source_dir / "workspaces" / "heart.json").read_text())
    for p in heart["processors"]:
        if p["id"] == "collect":
            p["properties"]["size"] = [160, 120]
    workspace = tmp_path / "workspaces" / "heart.json"
    workspace.write_text(json.dumps(heart))
    # Its "../data/carotid.vtk" is read from the copy's data folder only when that folder is in
    # the data search path: the editor reads nothing outside it (a folder next to the
    # workspace's is not in it by itself).
    editor = Editor(strata_exe, workspace,
                    env={**os.environ, "STRATA_DATA": str(tmp_path / "data")})
    try:
        browser.get(editor.page)
        wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == 11)
        editor.wait_render(0, timeout=300)
        wait_for(browser, lambda d: d.execute_script(
            "const i = document.getElementById('preview'); return i.complete && i.naturalWidth;") == 160)
        screenshot(browser, "heart_loaded")
        before = preview_pixels(editor, tmp_path, "before.png")
        first = preview_number(editor)

        # Move the vessel's opacity slider: the preview's pixels change.
        select_node(browser, "vesselLook")
        retry(lambda: ActionChains(browser).move_to_element_with_offset(
            find(browser, ".prop[data-path='vesselLook.opacity'] input[type=range]"), -40, 0)
            .click().perform())
        wait_for(browser, lambda d: preview_number(editor) > first, timeout=300)
        state = editor.wait_render(first, timeout=300)
        look = next(n for n in state["nodes"] if n["id"] == "vesselLook")
        opacity = next(p for p in look["properties"] if p["identifier"] == "opacity")["value"]
        assert 0.05 < opacity < 0.4, opacity
        after = preview_pixels(editor, tmp_path, "after.png")
        assert np.abs(after - before).max() > 0.02, "the preview did not change"
        wait_for(browser, lambda d: d.find_element("id", "preview").get_attribute("data-render") ==
                 str(state["preview"]["number"]))
        screenshot(browser, "heart_opacity_moved")

        # Add a processor from the palette and connect it; undo the connection.
        find(browser, "#search").send_keys("bounding")
        retry(lambda: find(browser, "#types .type[data-type='BoundingBoxMesh']").click())
        wait_for(browser, lambda d: d.find_elements("css selector",
                                                    "g.node[data-id='boundingBoxMesh1']"))
        drag_connect(browser, "anatomy.volume", "boundingBoxMesh1.volume")
        drag_connect(browser, "boundingBoxMesh1.mesh", "collect.meshes")
        wait_for(browser, lambda d: ["boundingBoxMesh1.mesh", "collect.meshes"] in
                 editor.request("GET", "/api/state")[1]["workspace"]["connections"])
        screenshot(browser, "heart_box_added")
        find(browser, "#graph").send_keys(Keys.CONTROL, "z")
        wait_for(browser, lambda d: ["boundingBoxMesh1.mesh", "collect.meshes"] not in
                 editor.request("GET", "/api/state")[1]["workspace"]["connections"])
        assert ["anatomy.volume", "boundingBoxMesh1.volume"] in \
            editor.request("GET", "/api/state")[1]["workspace"]["connections"]
    finally:
        assert editor.stop() == 0


def test_a_scene_from_an_empty_workspace(strata_exe, browser, run_cli, source_dir, tmp_path):
    shutil.copy(source_dir / "data" / "carotid_lumen.vtp", tmp_path)
    workspace = tmp_path / "scene.json"
    editor = Editor(strata_exe, workspace)
    try:
        browser.get(editor.page)
        wait_for(browser, lambda d: d.find_elements("css selector", "#types .type"))
        for type_name in ("MeshSource", "MeshAppearance", "FragmentCollector", "HybridCompositor",
                          "ImageWriter"):
            count = len(editor.request("GET", "/api/state")[1]["nodes"])
            retry(lambda: find(browser, f"#types .type[data-type='{type_name}']").click())
            wait_for(browser, lambda d: len(d.find_elements("css selector", "g.node")) == count + 1)
        # The file from the chooser (the data search path's files).
        select_node(browser, "meshSource1")
        chooser = ".prop[data-path='meshSource1.file'] select"
        retry(lambda: find(browser, chooser).click())
        wait_for(browser, lambda d: len(d.find_elements("css selector", chooser + " option")) > 1)
        from selenium.webdriver.support.ui import Select

        retry(lambda: Select(find(browser, chooser)).select_by_value("carotid_lumen.vtp"))
        # Wire it by dragging.
        drag_connect(browser, "meshSource1.mesh", "meshAppearance1.input")
        drag_connect(browser, "meshAppearance1.output", "fragmentCollector1.meshes")
        drag_connect(browser, "fragmentCollector1.fragments", "hybridCompositor1.fragments")
        drag_connect(browser, "hybridCompositor1.image", "imageWriter1.image")
        wait_for(browser, lambda d: len(editor.request("GET", "/api/state")[1]["workspace"]
                                        ["connections"]) == 4)
        # The look, the image size and the camera in their fields.
        select_node(browser, "meshAppearance1")
        type_into(browser, ".prop[data-path='meshAppearance1.opacity'] input[type=number]", 0.6)
        select_node(browser, "fragmentCollector1")
        size = ".prop[data-path='fragmentCollector1.size'] input[type=number]"
        type_into(browser, size, 80, 0)
        type_into(browser, size, 60, 1)
        camera = ".prop[data-path='fragmentCollector1.camera'] input[type=number]"
        # One field at a time, in an order that never passes through a degenerate camera (the
        # engine would refuse an up vector of zero length): up's z before its y.
        for index, value in [(0, 206.5), (1, -4.0), (2, 88.25), (3, 137.5), (4, 104.0), (5, 23.0),
                             (8, 1.0), (7, 0.0)]:
            type_into(browser, camera, value, index)
        type_into(browser, camera, 1.0, 11)  # near

        def collector_values():
            state = editor.request("GET", "/api/state")[1]
            collect = next(n for n in state["nodes"] if n["id"] == "fragmentCollector1")
            return {p["identifier"]: p["value"] for p in collect["properties"]}

        wait_for(browser, lambda d: collector_values()["camera"]["near"] == 1.0)
        values = collector_values()
        assert values["size"] == [80, 60] and values["camera"]["up"] == [0.0, 0.0, 1.0], values
        state = editor.wait_render(-1, timeout=300)  # no render pending
        assert state["preview"]["port"] == "hybridCompositor1.image", state["preview"]
        assert state["preview"]["error"] == ""
        wait_for(browser, lambda d: d.execute_script(
            "const i = document.getElementById('preview'); return i.complete && i.naturalWidth;") == 80)
        screenshot(browser, "empty_workspace_scene")
        preview = preview_pixels(editor, tmp_path, "preview.png")
        assert preview[..., :3].max() > 0.1, "the preview shows nothing"

        retry(lambda: find(browser, "#save").click())
        wait_for(browser, lambda d: workspace.exists() and d.find_element("id", "dirty").text == "")
        ran = run_cli("run", workspace, "--output", tmp_path / "out")
        assert ran.returncode == 0, ran.stderr
        np.testing.assert_array_equal(strata.read_image(tmp_path / "out" / "imageWriter1.png").color,
                                      preview)
    finally:
        assert editor.stop() == 0
