"""A walk's ``replay.html`` opened in a real browser: headless Chromium draws the robot.

A one-step walk (no pre-training, no plots: the cheapest walk there is) writes its run
folder; Chromium (Debian's ``chromium`` package, installed by ``.ci/run``) loads the
self-contained Meshcat page from disk, runs its three.js scene for a second of virtual
time and takes a screenshot. The screenshot must show the robot: Atlas is drawn in dark
grey and orange on Meshcat's light-grey background and green ground, while an empty
scene, a blank page or an error page has (almost) no such pixels.

Skipped where no Chromium is installed, except under CI (``CI`` set), where it fails.
"""

import os
import shutil
import subprocess

import numpy as np
import pytest

#: A walk and a Chromium run (about 10 s and 5-30 s).
pytestmark = pytest.mark.slow

BROWSERS = ("chromium", "chromium-browser", "google-chrome")
WINDOW = (1280, 800)
#: Virtual time the page runs before the screenshot [ms]: the scene is decoded and drawn
#: on load; a longer budget only renders more animation frames (slow in software GL).
VIRTUAL_TIME_BUDGET_MS = 1000
#: Wall-clock limit of one Chromium run [s] (about 5-30 s here, on a loaded machine).
CHROMIUM_TIMEOUT_S = 240
#: Rows at the top left out of the pixel counts: Meshcat's dark "Open Controls" bar.
TOP_ROWS_IGNORED = 30
#: Thresholds, calibrated on this machine (Chromium 156, 1280 x 800): the walk's replay
#: gives about 5 % dark pixels and 1300 orange ones; an empty Meshcat scene 0 % and 155
#: (its axes triad); a plain error page 0.04 % and 0.
MIN_DARK_FRACTION = 0.01
MIN_ORANGE_PIXELS = 500
MIN_STD = 0.05


def _browser() -> str | None:
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.fixture(scope="module")
def browser() -> str:
    path = _browser()
    if path is None:
        reason = f"no headless browser found (looked for {', '.join(BROWSERS)} on PATH)"
        if os.environ.get("CI"):
            pytest.fail(f"{reason}; .ci/run installs Debian's chromium, CI must have it")
        pytest.skip(f"{reason}; install Debian's chromium package to run this test")
    return path


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    from atlas_drake.sim.scenario import Scenario
    from atlas_drake.sim.walk import walk

    scenario = Scenario()
    scenario.gait.steps = 1
    scenario.gait.pretrain = False
    folder = tmp_path_factory.mktemp("walk")
    result = walk(scenario, folder, replay=True, plots=False, progress=False)
    assert result.exit_status == 0, result.summary["end_reason"]
    path = result.files["replay"]
    assert path.is_file() and path.stat().st_size > 100_000, path
    return path


def screenshot(browser: str, page, png, profile) -> subprocess.CompletedProcess:
    """Headless Chromium: load ``page`` (a file), let it run, write ``png``."""
    command = [
        browser,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={profile}",
        f"--window-size={WINDOW[0]},{WINDOW[1]}",
        f"--virtual-time-budget={VIRTUAL_TIME_BUDGET_MS}",
        f"--screenshot={png}",
        page.resolve().as_uri(),
    ]
    return subprocess.run(
        command, capture_output=True, text=True, timeout=CHROMIUM_TIMEOUT_S, check=False
    )


def robot_pixels(image: np.ndarray) -> dict:
    """Pixel statistics of an RGB(A) screenshot with values in [0, 1]."""
    rgb = image[TOP_ROWS_IGNORED:, :, :3]
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    dark = rgb.max(axis=2) < 0.25
    orange = (r > 0.75) & (g > 0.3) & (g < 0.7) & (b < 0.35)
    return {
        "dark_fraction": float(dark.mean()),
        "orange_pixels": int(orange.sum()),
        "std": float(rgb.std()),
    }


def test_replay_draws_the_robot_in_chromium(browser, replay, tmp_path):
    import matplotlib.image

    png = tmp_path / "replay.png"
    profile = tmp_path / "profile"
    profile.mkdir()
    run = screenshot(browser, replay, png, profile)
    assert run.returncode == 0 and png.is_file(), (
        f"Chromium exited with status {run.returncode} and wrote no screenshot of {replay}:\n"
        f"{run.stderr[-2000:]}"
    )
    image = matplotlib.image.imread(png)
    assert image.shape[:2] == (WINDOW[1], WINDOW[0]), image.shape
    stats = robot_pixels(image)
    where = f"screenshot {png} of {replay}: {stats}"
    assert stats["std"] > MIN_STD, f"a (nearly) uniform page: {where}"
    assert stats["dark_fraction"] > MIN_DARK_FRACTION, f"no dark robot links: {where}"
    assert stats["orange_pixels"] > MIN_ORANGE_PIXELS, f"no orange robot parts: {where}"
