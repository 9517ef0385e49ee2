"""A headless Chromium opens the exported replay page with no server and no network, and shows the scene.

`COSMOS_UPDATE_SCREENSHOT=1 pytest --runslow tests/viz/test_browser.py` also writes the screenshot to
docs/images/meshcat.png (the picture in docs/visualisation.md).
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from cosmos_lang import compile_source
from cosmos_lang.runtime.api import run_plan
from cosmos_lang.viz.replay import export_html

CHROMIUM = Path("/usr/bin/chromium")
DOC_IMAGE = Path(__file__).resolve().parents[2] / "docs" / "images" / "meshcat.png"
WIDTH, HEIGHT = 800, 600

PROGRAM = """\
tool peg
start at qdown
fixture table box size(600 mm, 500 mm, 20 mm) at trans(550 mm, -150 mm, 150 mm)
obstacle crate box size(120 mm, 120 mm, 120 mm) at trans(450 mm, 150 mm, 220 mm) influence 60 mm
obstacle ball sphere radius 40 mm at trans(700 mm, -350 mm, 400 mm) influence 80 mm
move to trans(550 mm, -150 mm, 300 mm) * rotx(180 deg) speed 300 mm/s
"""


def orange(pixels: np.ndarray) -> np.ndarray:
    """Pixels of the arm's orange (0.93, 0.55, 0.14) under any lighting: its hue, saturated, not dark."""
    r, g, b = (pixels[..., k].astype(float) for k in range(3))
    return (r > 90) & (g > 0.40 * r) & (g < 0.75 * r) & (b < 0.35 * r)


def red(pixels: np.ndarray) -> np.ndarray:
    """The translucent obstacles' red over the blue background: red above green, green low."""
    r, g = (pixels[..., k].astype(float) for k in range(2))
    return (r > g + 40) & (g < 0.45 * r) & ~orange(pixels)


def floor_grid(pixels: np.ndarray) -> np.ndarray:
    """The floor grid's light grey lines over the dark blue background: not blue, not dark, not orange."""
    r, g, b = (pixels[..., k].astype(float) for k in range(3))
    return (r > 100) & (b - r < 50) & (np.abs(g - r) < 40)


@pytest.mark.slow
@pytest.mark.skipif(not CHROMIUM.exists(), reason="no /usr/bin/chromium (apt install chromium; CI installs it)")
def test_the_exported_page_shows_the_arm_in_a_headless_browser(tmp_path):
    _, recording = run_plan(compile_source(PROGRAM, "shot.cos"), duration_limit_s=0.3)
    page = export_html(recording, tmp_path / "replay.html")
    shot = tmp_path / "shot.png"
    env = {**os.environ, "HOME": str(tmp_path)}  # a profile of its own; no proxy, nothing to fetch
    completed = subprocess.run(
        [str(CHROMIUM), "--headless=new", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--no-first-run", "--disable-extensions", "--proxy-server=127.0.0.1:9",
         f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}", f"--window-size={WIDTH},{HEIGHT}",
         "--virtual-time-budget=3000", page.as_uri()],
        capture_output=True, timeout=120, env=env, check=False,
    )
    assert shot.exists(), completed.stderr.decode(errors="replace")[-2000:]
    pixels = np.asarray(Image.open(shot).convert("RGB"))
    assert pixels.shape == (HEIGHT, WIDTH, 3)
    n_orange, n_red = int(orange(pixels).sum()), int(red(pixels).sum())
    below = pixels[3 * HEIGHT // 4:]  # the bottom quarter of the view: the floor in front of the arm, nothing else
    n_grid = int(floor_grid(below).sum())
    print(f"orange pixels: {n_orange}, red pixels: {n_red}, floor grid pixels in the bottom quarter: {n_grid}, "
          f"distinct colours: {len(np.unique(pixels.reshape(-1, 3), axis=0))}")
    assert n_orange > 0.01 * WIDTH * HEIGHT  # the arm covers a good part of the view
    assert n_red > 500  # the obstacles and their shells
    assert n_grid > 0.003 * below.shape[0] * below.shape[1]  # the floor is under the arm (not a band far behind it)
    if os.environ.get("COSMOS_UPDATE_SCREENSHOT") == "1":
        Image.open(shot).convert("RGB").quantize(colors=128).save(DOC_IMAGE, optimize=True)


def test_the_colour_tests_tell_the_arm_from_the_background():
    arm = np.array([[[237, 140, 36], [120, 70, 18]]], dtype=np.uint8)  # lit and in shadow
    background = np.array([[[120, 180, 240], [20, 20, 120]], [[128, 128, 128], [255, 255, 255]]], dtype=np.uint8)
    assert orange(arm).all() and not orange(background).any() and not red(arm).any()
    assert red(np.array([[[180, 40, 60]]], dtype=np.uint8)).all() and not red(background).any()
    grid_lines = np.array([[[192, 196, 210], [150, 155, 180]]], dtype=np.uint8)  # a 0.5 m line, and one blended by antialiasing
    sky = np.array([[[38, 46, 128], [65, 91, 162], [120, 180, 240]]], dtype=np.uint8)  # the background, bottom to top
    assert floor_grid(grid_lines).all() and not floor_grid(sky).any() and not floor_grid(arm).any()
