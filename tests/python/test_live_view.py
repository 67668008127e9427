"""The live view (net.show(), issue 25) in headless Chromium: the page shows the network's
image, a drag in it orbits the camera and a new frame shows it, an edit made from Python while
it shows renders a new frame, and the view's server refuses what is not its own page's; and
in a notebook served by a Jupyter notebook server the test starts, a drag in the view of a
cell's output renders the orbited camera."""

import http.client
import json
import os
import secrets
import signal
import socket
import subprocess
import sys
import time
import urllib.parse
import urllib.request

import pytest

import strata
from test_editor import chromium, wait_for

# The page's image, drawn into a canvas and summed: changes when the pixels do.
CHECKSUM = """
const img = document.getElementById("view");
if (!img.complete || !img.naturalWidth) return null;
const c = document.createElement("canvas");
c.width = img.naturalWidth; c.height = img.naturalHeight;
const g = c.getContext("2d"); g.drawImage(img, 0, 0);
const d = g.getImageData(0, 0, c.width, c.height).data;
let s = 0; for (let i = 0; i < d.length; ++i) s = (s * 31 + d[i]) % 1000000007;
return [Number(img.dataset.frame || 0), c.width, c.height, s];
"""


@pytest.fixture()
def view(source_dir):
    net = strata.load(source_dir / "workspaces" / "examples" / "mesh_opaque.json")
    net["collect"].size = (160, 120)
    shown = net.show("compose.image")
    yield net, shown
    shown.close()


def shown_after(driver, frame):
    return wait_for(driver, lambda d: (lambda r: r if r and r[0] > frame else None)(
        d.execute_script(CHECKSUM)))


def test_a_drag_orbits_and_a_python_edit_renders(view):
    net, shown = view
    driver = chromium(window="400,300")
    try:
        driver.get(shown.url)
        first = shown_after(driver, 0)
        assert first[1:3] == [160, 120]
        camera = net["collect"].camera
        from selenium.webdriver.common.action_chains import ActionChains

        img = driver.find_element("id", "view")
        ActionChains(driver).click_and_hold(img).move_by_offset(20, 0).move_by_offset(
            20, 0).release().perform()
        wait_for(driver, lambda d: net["collect"].camera != camera)
        dragged = shown_after(driver, shown.frame_number - 1)
        assert dragged[3] != first[3], "the orbited view shows other pixels"
        moved = net["collect"].camera
        assert moved["to"] == camera["to"] and moved["from"] != camera["from"]
        # Edited from Python while it shows: the page gets the new frame.
        net["look"].color = (0.2, 0.8, 0.2)
        edited = shown_after(driver, dragged[0])
        assert edited[3] != dragged[3]
    finally:
        driver.quit()


def request(shown, method, path, body=None, host=None, token=True):
    url = urllib.parse.urlsplit(shown.url)
    query = url.query if token else "token=nope"
    connection = http.client.HTTPConnection(url.hostname, url.port, timeout=30)
    headers = {"Host": host or url.netloc}
    if body is not None:
        headers["Content-Type"] = "application/json"
    connection.request(method, f"{path}?{query}", body=body, headers=headers)
    response = connection.getresponse()
    return response.status, response.read().decode(errors="replace")


def test_the_server_refuses_what_is_not_its_pages(view):
    net, shown = view
    shown.wait_for_frame(0)
    assert request(shown, "GET", "/", token=False) == (
        403, "strata live view: wrong or missing token")
    status, text = request(shown, "GET", "/", host="evil.example:80")
    assert status == 403 and "is not this view's" in text
    assert request(shown, "POST", "/move", body="{")[0] == 400
    assert request(shown, "POST", "/move", body=json.dumps({"action": "spin"}))[0] == 400
    status, text = request(shown, "POST", "/move",
                           body=json.dumps({"action": "orbit", "dx": float("nan")}))
    assert status == 400 and "finite" in text
    assert request(shown, "POST", "/move", body="x" * 5000)[0] == 413
    assert request(shown, "GET", "/etc/passwd")[0] == 404
    assert request(shown, "GET", "/frame", body=None)[0] in (200, 204)
    # After all that, the view and the network still work.
    before = shown.frame_number
    net["look"].color = (0.9, 0.9, 0.2)
    assert shown.wait_for_frame(before) > before
    shown.close()  # the network is its own again: it runs on this thread without the view
    net["look"].color = (0.1, 0.1, 0.1)
    assert "compose" in [r["id"] for r in net.run("compose", progress=False)["ran"]]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_live_view_orbits_in_a_running_notebook(source_dir, tmp_path):
    # A notebook server of its own (Debian's jupyter-notebook), a notebook that shows a live
    # view, run in headless Chromium: the view appears in the cell's output and a drag in it
    # renders the orbited camera.
    nbformat = pytest.importorskip("nbformat")
    workspace = source_dir / "workspaces" / "examples" / "mesh_opaque.json"
    cell = (f"import strata\nnet = strata.load({str(workspace)!r})\n"
            "net['collect'].size = (160, 120)\nview = net.show('compose.image')\nview")
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(cell)]),
                   str(tmp_path / "live.ipynb"))
    port, token = free_port(), secrets.token_hex(16)
    log = open(tmp_path / "server.log", "w")
    server = subprocess.Popen(
        [sys.executable, "-m", "notebook", "--no-browser", "--ip=127.0.0.1", f"--port={port}",
         f"--NotebookApp.token={token}", f"--notebook-dir={tmp_path}"]
        + (["--allow-root"] if os.geteuid() == 0 else []),  # CI runs as root
        stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
        env=dict(os.environ, PYDEVD_DISABLE_FILE_VALIDATION="1", JUPYTER_RUNTIME_DIR=str(
            tmp_path / "runtime"), JUPYTER_CONFIG_DIR=str(tmp_path / "config"),
            JUPYTER_DATA_DIR=str(tmp_path / "data")))
    driver = None
    try:
        for _ in range(600):
            if server.poll() is not None:
                break
            try:
                with urllib.request.urlopen(
                        f"http://127.0.0.1:{port}/api/status?token={token}", timeout=1):
                    break
            except OSError:
                time.sleep(0.1)
        else:
            pytest.fail("the notebook server did not start: " + (tmp_path / "server.log")
                        .read_text())
        driver = chromium(window="1200,900")
        driver.get(f"http://127.0.0.1:{port}/notebooks/live.ipynb?token={token}")
        wait_for(driver, lambda d: d.execute_script(
            "return !!(window.Jupyter && Jupyter.notebook && Jupyter.notebook.kernel && "
            "Jupyter.notebook.kernel.is_connected())"), timeout=120)
        driver.execute_script("Jupyter.notebook.execute_all_cells()")
        frame = wait_for(driver, lambda d: d.find_elements(
            "css selector", ".output_area iframe") or None, timeout=120)[0]
        assert frame.get_attribute("src").startswith("http://127.0.0.1:")
        driver.switch_to.frame(frame)
        first = shown_after(driver, 0)
        assert first[1:3] == [160, 120]
        from selenium.webdriver.common.action_chains import ActionChains

        img = driver.find_element("id", "view")
        ActionChains(driver).click_and_hold(img).move_by_offset(25, 0).move_by_offset(
            25, 0).release().perform()
        orbited = wait_for(driver, lambda d: (lambda r: r if r and r[3] != first[3] else None)(
            d.execute_script(CHECKSUM)))
        assert orbited[0] > first[0]
    finally:
        if driver is not None:
            driver.quit()
        os.killpg(server.pid, signal.SIGTERM)  # the server and its kernel
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
            server.wait()
        log.close()
