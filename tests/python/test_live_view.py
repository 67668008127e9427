"""The live view (net.show(), issue 25) in headless Chromium: the page shows the network's
image, a drag in it orbits the camera and a new frame shows it, an edit made from Python while
it shows renders a new frame, and the view's server refuses what is not its own page's."""

import http.client
import json
import urllib.parse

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
