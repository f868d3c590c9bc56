"""report.html in a real headless browser (Debian's chromium, installed by `make test`):
it loads offline with no console errors and every figure shows."""

import shutil
import subprocess
import sys

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan")
    r = subprocess.run([sys.executable, "-m", "hydrogas", "test-plan", "--frequencies", "2,5", "--amplitudes", "20,50mm",
                        "--cycles", "3", "--output", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out / "report.html"


def test_the_report_shows_every_figure_with_no_console_error(report, tmp_path):
    from playwright.sync_api import sync_playwright

    problems = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: problems.append(str(e)))
        failed = []
        page.on("requestfailed", lambda r: failed.append(r.url))
        page.goto(report.as_uri())
        page.wait_for_load_state("load")
        images = page.evaluate("Array.from(document.images).map(i => [i.complete, i.naturalWidth, i.naturalHeight, i.alt])")
        text = page.inner_text("body")
        shot = tmp_path / "report.png"
        page.screenshot(path=str(shot), full_page=True)
        browser.close()
    assert problems == [] and failed == []
    assert len(images) == 6  # loops, damping at 2 and 5 Hz, peak damping, characteristic, static
    assert all(done and w > 300 and h > 200 for done, w, h, _ in images), images
    assert "1 of 4 points left the model's validity" in text
    assert "5 Hz / 50 mm" in text
    # The screenshot is a real rendering: tall (figures inline) and not blank.
    from PIL import Image

    img = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert img.shape[0] > 2000 and img.std() > 10
