"""The replay opens in headless Chromium, offline, without JavaScript errors, arm drawn."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from lwa4_drake.results.run_folder import run_to_folder
from lwa4_drake.simulation.scenario import load_scenario

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None,
                                reason="Debian's chromium is not installed (apt-get install chromium)")

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--enable-unsafe-swiftshader", "--enable-logging=stderr", "--v=0",
         "--window-size=800,600", "--timeout=4000"]


@pytest.fixture(scope="module")
def replay(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("replay")
    run_to_folder(load_scenario("benchmark", ["duration=1.0"]), out)
    return out / "replay.html"


def test_replay_is_self_contained(replay):
    page = replay.read_text()
    assert "<script src=" not in page and "<link rel=\"stylesheet\" href=" not in page
    assert "lwa4_drake replay: benchmark" in page


def screenshot(url: str, shot: Path, attempts: int = 4, timeout: float = 45.0) -> str:
    """Chromium's console log for a headless screenshot of `url`.

    The screenshot is taken after 4 s of real time (`--timeout`): with
    `--virtual-time-budget` headless Chromium hung in about one run of three here. An
    attempt that hangs all the same is killed with all its processes and tried again with
    a fresh profile. A normal attempt takes about 2 s.
    """
    for _ in range(attempts):
        with tempfile.TemporaryDirectory() as profile:
            process = subprocess.Popen(
                [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--screenshot={shot}", url],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                start_new_session=True)
            try:
                _, stderr = process.communicate(timeout=timeout)
                return stderr
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.communicate()
    pytest.fail(f"headless Chromium did not finish in {attempts} attempts of {timeout:g} s")


def test_replay_renders_the_arm_without_javascript_errors(replay, tmp_path):
    shot = tmp_path / "shot.png"
    stderr = screenshot(replay.as_uri(), shot)
    console_errors = [line for line in stderr.splitlines()
                      if "CONSOLE" in line and ("Uncaught" in line or "Error" in line)]
    assert not console_errors, console_errors
    import matplotlib.image

    pixels = matplotlib.image.imread(shot)[:, :, :3]
    assert len(np.unique((pixels * 255).astype(int).reshape(-1, 3), axis=0)) > 50  # not blank
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    arm_blue = (blue > red + 0.25) & (blue > green + 0.1)  # the links' rgba 0.2, 0.45, 0.8
    assert arm_blue.sum() > 500, arm_blue.sum()
