"""The documentation site, built and opened in headless Chromium: the home page and a guide
page show their picture and the navigation (docs/; README, "Quick start", command 3)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BUILT = ROOT / "docs" / "_build" / "html"
CHROMIUM = shutil.which("chromium")

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium "
                                                          "(apt-get install chromium)")


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The built site: docs/_build/html if it is there (CI builds it first), else built now,
    warnings as errors."""
    if (BUILT / "index.html").exists():
        return BUILT
    pytest.importorskip("sphinx", reason='the site needs the docs extra: pip install ".[docs]"')
    out = tmp_path_factory.mktemp("html")
    subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                    str(ROOT / "docs"), str(out)], check=True, timeout=600)
    return out


def chromium(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", *args],
                          capture_output=True, text=True, timeout=120, check=True)


@pytest.mark.parametrize(("page", "picture"), [
    ("index.html", "serve_raise_hand.png"),
    ("guide/person.html", "separation_serve_raise_hand.png"),
])
def test_the_page_shows_its_picture_and_the_navigation(site, page, picture):
    dom = chromium("--dump-dom", (site / page).as_uri()).stdout
    images = re.findall(r'<img[^>]*src="([^"]+)"', dom)
    shown = [src for src in images if src.endswith("/" + picture)]
    assert shown, images
    assert (site / page).parent.joinpath(shown[0]).resolve().is_file()
    sidebar = dom.split('class="sidebar-tree"', 1)[1].split("</div>", 1)[0]
    for title in ("Getting started", "Tutorials", "User guide", "Reference", "Results"):
        assert f">{title}</a>" in sidebar, title


def test_the_home_page_renders(site, tmp_path):
    import matplotlib.image

    shot = tmp_path / "home.png"
    chromium(f"--screenshot={shot}", "--window-size=1024,768", (site / "index.html").as_uri())
    pixels = matplotlib.image.imread(shot)
    assert pixels.shape[:2] == (768, 1024)
    assert pixels[..., :3].std() > 0.05  # text and the replay frame, not a blank page
