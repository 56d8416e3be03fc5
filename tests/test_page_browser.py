"""The results page of a QUICK reproduction as a browser shows it (make test-full): headless Chromium loads
results/index.html, every image decodes (naturalWidth > 0) and every link resolves (an id on the page, or a file
that loads); a copy with a broken image, file link and anchor is caught.

The page is the one in $COATIMPACT_RESULTS (an existing results folder, e.g. `make reproduce QUICK=1`'s
results/), else a QUICK reproduction run for this test (`coatimpact reproduce --quick`, as `make reproduce
QUICK=1` runs it; about 10 minutes). Chromium is installed with apt-get when missing (as the make targets do);
the test is skipped only when it is missing and cannot be installed.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from coatimpact.verification.page import browser_check, chromium, screenshot

pytestmark = pytest.mark.full

RESULTS_ENV = "COATIMPACT_RESULTS"


def ensure_chromium() -> str:
    """Chromium's executable, installing the Debian package when it is missing and apt-get can."""
    if chromium() is None and shutil.which("apt-get") and os.geteuid() == 0:
        subprocess.run("apt-get update -qq && apt-get install -y -qq chromium", shell=True, capture_output=True,
                       timeout=1800)
    exe = chromium()
    if exe is None:
        pytest.skip("chromium is not installed and could not be installed (apt-get missing or not root)")
    return exe


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> Path:
    given = os.environ.get(RESULTS_ENV)
    if given:
        folder = Path(given)
        assert (folder / "index.html").is_file(), f"${RESULTS_ENV} = {given} has no index.html"
        return folder
    folder = tmp_path_factory.mktemp("reproduce") / "results"
    cli = Path(sys.executable).with_name("coatimpact")
    command = [str(cli)] if cli.exists() else [sys.executable, "-m", "coatimpact.cli"]
    done = subprocess.run([*command, "reproduce", "--results", str(folder), "--workers", "2", "--quick"],
                          capture_output=True, text=True, timeout=3600)
    assert (folder / "index.html").is_file(), done.stdout[-3000:] + done.stderr[-3000:]
    return folder


def test_every_image_loads_and_every_link_resolves_in_chromium(results):
    ensure_chromium()
    r = browser_check(results / "index.html")
    assert r["images"] >= 20 and r["links"] > r["images"], r
    assert r["bad"] == [], "\n".join(r["bad"])


def test_the_browser_check_catches_a_broken_page(results):
    ensure_chromium()
    broken = results / "broken-page.html"
    broken.write_text((results / "index.html").read_text().replace(
        "</body>", '<img src="no-such.png"><a href="no-such/report.md">x</a><a href="#no-such-id">y</a></body>'))
    try:
        bad = browser_check(broken)["bad"]
    finally:
        broken.unlink()
    assert sorted(b.split(":")[0] for b in bad) == ["a #no-such-id", "a no-such/report.md", "img no-such.png"], bad


def test_the_top_of_the_page_is_rendered(results, tmp_path):
    ensure_chromium()
    png = screenshot(results / "index.html", tmp_path / "top.png", width=1400, height=1600)
    assert png is not None and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
