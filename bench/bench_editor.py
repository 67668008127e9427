"""Edit-to-preview latency of `strata edit`, and whether the page keeps handling input while a
render is in flight (docs/editor.md, "Measured").

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_editor.py [--size 800] [--repeats 7]

On the heart scene (workspaces/heart.json at SIZE x SIZE):
  1. `strata run --stats` of the same workspace, REPEATS times: the command's wall time and the
     compositor's own time in its statistics;
  2. in the editor, REPEATS edits of compose.background (a property that invalidates only the
     compositor): the time from the edit's request to the new preview PNG in hand;
  3. while the editor renders, the answer time of GET /api/state and, in headless Chromium, the
     longest gap of the page's event loop and the time a pan of the graph takes.
Prints medians (and the spread) as a Markdown table.
"""

import argparse
import json
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE.parent
sys.path.insert(0, str(SOURCE / "tests" / "python"))
from test_editor import Editor  # noqa: E402  (the tests' server driver)


def median_spread(values):
    return statistics.median(values), min(values), max(values)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--size", type=int, default=800)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--exe", default=str(SOURCE / "build" / "apps" / "strata"))
    args = parser.parse_args()

    work = pathlib.Path(tempfile.mkdtemp(prefix="strata_bench_editor_"))
    heart = json.loads((SOURCE / "workspaces" / "heart.json").read_text())
    for p in heart["processors"]:
        if "file" in p.get("properties", {}):
            p["properties"]["file"] = str(SOURCE / "data" / "carotid.vtk")
        if p["id"] == "collect":
            p["properties"]["size"] = [args.size, args.size]
    workspace = work / "heart.json"
    workspace.write_text(json.dumps(heart))

    # 1. The command line.
    cli_wall, cli_compose = [], []
    for i in range(args.repeats):
        start = time.perf_counter()
        subprocess.run([args.exe, "run", str(workspace), "--output", str(work / "out"),
                        "--stats", str(work / "stats.json")], check=True, capture_output=True)
        cli_wall.append((time.perf_counter() - start) * 1000)
        ran = json.loads((work / "stats.json").read_text())["run"]["ran"]
        cli_compose.append(next(r["milliseconds"] for r in ran if r["id"] == "compose"))
        print(f"strata run {i + 1}/{args.repeats}: {cli_wall[-1]:.0f} ms", file=sys.stderr)

    # 2. The editor: compositor-only edits.
    editor = Editor(args.exe, workspace)
    latencies, editor_compose = [], []
    try:
        state = editor.wait_render(0, timeout=600)
        for i in range(args.repeats):
            number = state["preview"]["number"]
            value = [0.05, 0.05, 0.07 + 0.01 * (i % 2 + 1), 1.0]
            start = time.perf_counter()
            editor.request("POST", "/api/edit", {"op": "set", "path": "compose.background",
                                                 "value": value})
            while True:
                state = editor.request("GET", "/api/state")[1]
                if state["preview"]["number"] > number and not state["preview"]["pending"]:
                    break
                time.sleep(0.002)
            status, png = editor.request("GET", "/api/preview.png")
            latencies.append((time.perf_counter() - start) * 1000)
            compose = next(n for n in state["nodes"] if n["id"] == "compose")
            editor_compose.append(compose["milliseconds"])
            print(f"edit {i + 1}/{args.repeats}: {latencies[-1]:.0f} ms", file=sys.stderr)

        # 3. Input while a render is in flight.
        state_times = []
        stop = threading.Event()

        def keep_rendering():
            k = 0
            while not stop.is_set():
                k += 1
                editor.request("POST", "/api/edit", {"op": "set", "path": "compose.background",
                                                     "value": [0.05, 0.05, 0.05 + 0.01 * (k % 3), 1.0]})

        renderer = threading.Thread(target=keep_rendering)
        renderer.start()
        time.sleep(0.3)
        for _ in range(20):
            start = time.perf_counter()
            editor.request("GET", "/api/state")
            state_times.append((time.perf_counter() - start) * 1000)
            time.sleep(0.05)
        page = page_responsiveness(editor)
        stop.set()
        renderer.join()
    finally:
        editor.stop()
        shutil.rmtree(work, ignore_errors=True)

    def row(name, values):
        m, lo, hi = median_spread(values)
        return f"| {name} | {m:.0f} | {lo:.0f}–{hi:.0f} |"

    print(f"\nheart.json at {args.size}x{args.size}, {args.repeats} repeats (llvmpipe):\n")
    print("| measured | median ms | range ms |\n|---|---|---|")
    print(row("`strata run` of the workspace, wall time", cli_wall))
    print(row("  its compositor (HybridCompositor, from --stats)", cli_compose))
    print(row("editor: compositor-only edit → new preview PNG in hand", latencies))
    print(row("  its compositor run", editor_compose))
    print(row("editor: GET /api/state while renders run", state_times))
    if page:
        print(row("page: longest event-loop gap over 3 s of renders", [page["gap"]]))
        print(row("page: a 20-step pan of the graph while renders run", [page["pan"]]))


def page_responsiveness(editor):
    """The page's event-loop gaps and a pan's duration, in headless Chromium."""
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        return None
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,900"):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
    try:
        driver.set_script_timeout(60)
        driver.get(editor.page)
        time.sleep(2)
        gap = driver.execute_async_script("""
            const done = arguments[arguments.length - 1];
            let last = performance.now(), worst = 0;
            const end = last + 3000;
            (function tick() {
              const now = performance.now();
              worst = Math.max(worst, now - last);
              last = now;
              if (now < end) setTimeout(tick, 0); else done(worst);
            })();""")
        pan = driver.execute_script("""
            const svg = document.getElementById('graph');
            const r = svg.getBoundingClientRect();
            const t0 = performance.now();
            const at = (type, x) => new MouseEvent(type, {clientX: r.left + x, clientY: r.top + 400,
                                                          bubbles: true});
            svg.dispatchEvent(at('mousedown', 300));
            for (let i = 1; i <= 20; ++i) window.dispatchEvent(at('mousemove', 300 + 5 * i));
            window.dispatchEvent(at('mouseup', 400));
            return performance.now() - t0;""")
        return {"gap": gap, "pan": pan}
    finally:
        driver.quit()


if __name__ == "__main__":
    main()
