#!/usr/bin/python3
"""The grasp view in a real browser: headless Chromium (Debian's chromium, chromium-driver and
python3-selenium) loads each page that `bigrasp view` and `bigrasp validate --html` write.

For each page: no console error (the browser log, uncaught exceptions included, with every
host name unresolvable so that a page that fetched anything would log it); the canvas shows
the object (its projected centre has the object's colour, not the background) and the arrows
(pixels of the planned and measured arrow colours, which vanish when their layer is switched
off); the time slider moves the object (the pose the page exposes equals the recorded one for
the chosen sample, and the canvas pixels change). --figures DIR writes a screenshot of each
paper grasp there (docs/figures holds the committed ones).

usage: view_browser_test.py BIGRASP SOURCE_DIR WORK_DIR [--figures DIR] [--duration S]
"""
import argparse
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

from PIL import Image
from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

PAPER_GRASPS = ["rugby_symmetric", "rugby_semisymmetric", "rugby_irregular",
                "detergent_a", "detergent_b", "detergent_c"]
# Colours of view.js (kColors): arrows are unlit, so their interior pixels have exactly these
# sRGB values; 12 per channel allows for three.js's sRGB round trip and antialiased edges.
BACKGROUND = (0xF4, 0xF4, 0xF0)
PLANNED = (0x10, 0x40, 0xFF)
MEASURED = (0xE0, 0x00, 0xE0)
COLOR_TOLERANCE = 12
# A canvas region counts as showing an arrow with at least this many pixels of its colour: an
# arrow 2 px wide and 20 px long, well below what one planned force draws at 1000 x 640.
MIN_ARROW_PIXELS = 40
WINDOW = (1280, 720)

failures = []


def check(condition, what):
    print(("ok    " if condition else "FAIL  ") + what)
    if not condition:
        failures.append(what)


def near(rgb, target, tolerance=COLOR_TOLERANCE):
    return all(abs(a - b) <= tolerance for a, b in zip(rgb[:3], target))


def count_color(image, target):
    return sum(1 for p in image.getdata() if near(p, target))


def canvas_image(driver):
    canvas = driver.find_element(By.CSS_SELECTOR, "#scene canvas")
    return Image.open(io.BytesIO(canvas.screenshot_as_png)).convert("RGB")


def page_data(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    m = re.search(r'<script type="application/json" id="bigrasp-data">(.*?)</script>', text, re.S)
    return json.loads(m.group(1)), text


def start_browser(profile):
    options = Options()
    for flag in ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync",
                 f"--user-data-dir={profile}", f"--window-size={WINDOW[0]},{WINDOW[1]}",
                 # No host resolves: a page that fetched anything would fail and log it.
                 "--host-resolver-rules=MAP * ~NOTFOUND",
                 # WebGL without a GPU: SwiftShader, Chromium's software renderer.
                 "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]:
        options.add_argument(flag)
    options.binary_location = "/usr/bin/chromium"
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def run(cmd):
    print("$ " + " ".join(cmd), flush=True)
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        print(done.stdout + done.stderr)
    return done.returncode


def check_page(driver, path, name, figures):
    data, text = page_data(path)
    driver.get("file://" + os.path.abspath(path))
    WebDriverWait(driver, 60).until(
        lambda d: d.execute_script("return !!(window.bigraspView && window.bigraspView.ready)"))
    log = driver.get_log("browser")
    errors = [e for e in log if e["level"] in ("SEVERE", "ERROR")]
    check(not errors, f"{name}: no console error ({errors[:2]})")
    check("<script src" not in text and "<link " not in text,
          f"{name}: nothing loaded from outside the file")

    # The side panel is as wide as its widest table: no value is cut off at the default size.
    content, box = driver.execute_script(
        "const p = document.getElementById('panel'); return [p.scrollWidth, p.clientWidth];")
    check(content <= box, f"{name}: the side panel's tables fit ({content} px in {box} px)")

    view = "window.bigraspView"
    runs = data["runs"]
    samples = len(runs[0]["t_ms"]) if runs else 0
    # A sample in the hold phase, so that the measured forces have settled.
    if samples:
        driver.execute_script(f"{view}.setSample({samples - 1})")
    image = canvas_image(driver)
    width, height = image.size
    background = sum(1 for p in image.getdata() if near(p, BACKGROUND, 3))
    check(background < 0.97 * width * height, f"{name}: the canvas is not blank "
          f"({100 * background / (width * height):.1f} % background)")
    # The object: its centre, projected, is object-coloured (not background, not an arrow).
    cx, cy = driver.execute_script(f"return {view}.project({json.dumps(data['X_WO'][:3])})")
    scale = width / driver.execute_script(
        "return document.querySelector('#scene canvas').getBoundingClientRect().width")
    centre = image.getpixel((int(cx * scale), int(cy * scale)))
    check(not near(centre, BACKGROUND, 3), f"{name}: the object is drawn at its centre {centre}")
    planned = count_color(image, PLANNED)
    check(planned >= MIN_ARROW_PIXELS, f"{name}: planned force arrows drawn ({planned} px)")
    if samples:
        measured = count_color(image, MEASURED)
        check(measured >= MIN_ARROW_PIXELS, f"{name}: measured force arrows drawn ({measured} px)")
    # The colours are the arrows': switching their layers off removes them.
    driver.execute_script(f"{view}.setLayer('planned', false); {view}.setLayer('measured', false)")
    hidden = canvas_image(driver)
    check(count_color(hidden, PLANNED) < MIN_ARROW_PIXELS / 4 and
          count_color(hidden, MEASURED) < MIN_ARROW_PIXELS / 4,
          f"{name}: arrow colours vanish with their layers off")
    driver.execute_script(f"{view}.setLayer('planned', true); {view}.setLayer('measured', true)")
    if figures:
        driver.execute_script(f"{view}.setExaggeration(1)")
        shot = canvas_image(driver).resize((width // 2, height // 2), Image.LANCZOS)
        out = os.path.join(figures, f"view_{name}.png")
        shot.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(out, optimize=True)
        print(f"wrote {out} ({os.path.getsize(out)} bytes)")

    if samples < 2:
        return
    # The time slider: moving it to the last sample poses the object as recorded there
    # (motion scaled by 1000, so that a micrometre drift shows), and the canvas changes.
    k = 1000
    driver.execute_script(f"{view}.setExaggeration({k})")
    slide = ("const s = document.getElementById('time'); s.value = arguments[0];"
             "s.dispatchEvent(new Event('input'));")
    # Only the bodies: arrows, cones and the trace change with time on their own.
    for layer in ("planned", "measured", "cones", "trace", "contacts"):
        driver.execute_script(f"{view}.setLayer('{layer}', false)")
    driver.execute_script(slide, 0)
    before = canvas_image(driver)
    p0 = driver.execute_script(f"return {view}.objectPosition()")
    last = samples - 1
    driver.execute_script(slide, last)
    after = canvas_image(driver)
    p1 = driver.execute_script(f"return {view}.objectPosition()")
    q = data["quantum"]["position_m"]
    expected = [data["X_WO"][i] + k * q * runs[0]["X_WO"][last][i] for i in range(3)]
    error = math.dist(p1, expected)
    # Float32 matrices in three.js: 1e-7 relative of a 0.3 m position.
    check(error < 1e-6, f"{name}: slider pose = recorded pose x {k} (error {error:.2e} m)")
    moved = math.dist(p0, p1)
    check(moved > 0, f"{name}: the slider moves the object ({1e3 * moved:.3f} mm drawn)")
    changed = sum(1 for a, b in zip(before.getdata(), after.getdata()) if a != b)
    check(changed > 0, f"{name}: the hands and object drawn change with the slider ({changed} px)")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("bigrasp")
    parser.add_argument("source_dir")
    parser.add_argument("work_dir")
    parser.add_argument("--figures", help="write view_<grasp>.png screenshots here")
    parser.add_argument("--duration", default="2", help="hold of each page (s)")
    args = parser.parse_args()
    os.makedirs(args.work_dir, exist_ok=True)
    if args.figures:
        os.makedirs(args.figures, exist_ok=True)

    pages = []
    for name in PAPER_GRASPS:
        out = os.path.join(args.work_dir, f"{name}.html")
        code = run([args.bigrasp, "view", os.path.join(args.source_dir, "configs", f"{name}.yaml"),
                    "--out", out, "--duration", args.duration])
        check(code == 0, f"{name}: bigrasp view exits 0")
        if code == 0:
            print(f"{name}.html: {os.path.getsize(out)} bytes")
            pages.append((out, name, args.figures))
    plan = os.path.join(args.work_dir, "plan_only.html")
    check(run([args.bigrasp, "view", os.path.join(args.source_dir, "configs", "rugby_irregular.yaml"),
               "--out", plan, "--no-hold"]) == 0, "plan only: bigrasp view --no-hold exits 0")
    pages.append((plan, "plan_only", None))
    report = os.path.join(args.work_dir, "report.html")
    code = run([args.bigrasp, "validate",
                os.path.join(args.source_dir, "configs", "rugby_symmetric.yaml"), "--robustness",
                "--duration", "0.3", "--html", report])
    check(code in (0, 1), "validate --robustness --html writes its page")
    if os.path.exists(report):
        data, _ = page_data(report)
        names = [r["name"] for r in data["runs"]]
        check(len(names) > 1 and any(n.startswith("robustness") for n in names),
              f"validate --html: one run per hold ({len(names)}: {names[:3]} ...)")
        check(all(len(r["t_ms"]) > 1 for r in data["runs"] if r["simulated"]),
              "validate --html: every simulated hold is recorded")
        print(f"report.html: {os.path.getsize(report)} bytes")
        pages.append((report, "robustness_report", None))

    profile = tempfile.mkdtemp(prefix="bigrasp-view-chromium-")
    driver = start_browser(profile)
    try:
        for page in pages:
            check_page(driver, *page)
        # Every run of the report page draws.
        if os.path.exists(report):
            driver.get("file://" + os.path.abspath(report))
            WebDriverWait(driver, 60).until(
                lambda d: d.execute_script("return !!(window.bigraspView && window.bigraspView.ready)"))
            n = len(driver.execute_script("return window.bigraspView.runs()"))
            for i in range(n):
                driver.execute_script(f"window.bigraspView.setRun({i})")
            errors = [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
            check(not errors, f"report: all {n} runs shown without console error")
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)
    passed = "no" if failures else "all"
    print(f"{passed} checks passed; {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
