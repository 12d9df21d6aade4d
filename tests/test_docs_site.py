"""The documentation site: built with short missions, every notebook page shows its figures, no page holds a
traceback, and a real headless browser (Debian's chromium, driven by selenium) loads its pages cleanly."""

from __future__ import annotations

import functools
import http.server
import os
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted(p.stem for p in (ROOT / "examples").glob("*.ipynb"))
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")
CHROMIUM, CHROMEDRIVER = shutil.which("chromium") or "/usr/bin/chromium", shutil.which("chromedriver") or \
    "/usr/bin/chromedriver"


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    pytest.importorskip("myst_nb", reason="the site needs the docs extra: pip install -e '.[docs]'")
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "QUADFMU_NOTEBOOK_STOP": "5", "QUADFMU_NOTEBOOK_WORKERS": "2", "QUADFMU_NOTEBOOK_DRAWS": "300",
           "QUADFMU_NOTEBOOK_SEEDS": "20", "QUADFMU_NOTEBOOK_HOVER": "20", "QUADFMU_NOTEBOOK_MISSION_SEEDS": "3"}
    proc = subprocess.run([sys.executable, str(ROOT / "docs" / "build_site.py"), "--out", str(out)],
                          capture_output=True, text=True, timeout=1200, env=env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-5000:]
    assert proc.stdout.strip().splitlines()[-1].startswith(f"site: {out / 'index.html'} (")
    return out


def test_every_notebook_page_shows_its_figures_and_no_page_a_traceback(site):
    for name in NOTEBOOKS:
        page = (site / "notebooks" / f"{name}.html").read_text(encoding="utf-8")
        images = re.findall(r'<img[^>]+src="([^"]+)"', page)
        assert images, f"{name}: no figure"
        for src in images:
            assert src.startswith("data:image/") or (site / "notebooks" / src).resolve().is_file(), (name, src)
    pages = list(site.rglob("*.html"))
    assert len(pages) >= 15
    for page in pages:
        text = page.read_text(encoding="utf-8")
        assert "Traceback (most recent call last)" not in text, page


def test_the_front_page_the_guide_and_the_reference(site):
    front = (site / "index.html").read_text(encoding="utf-8")
    assert '<video controls' in front and (site / "_static" / "flight.mp4").stat().st_size > 10_000
    assert (site / "_static" / "flight.png").is_file()
    for page in ("model", "validation", "cosimulation", "fmus", "analysis", "sweeps", "performance", "architecture"):
        assert (site / "guide" / f"{page}.html").is_file()
    api = (site / "api.html").read_text(encoding="utf-8")
    for name in ("cosim.simulate", "cosim.Session", "cosim.RunOptions", "cosim.read_ssp", "cosim.write_ssp",
                 "cosim.sweeps.sweep", "cosim.quadrotor.linear.linearize", "build_system_fmu"):
        assert name in api, name
    assert "Parameters" in api and "Raises" in api  # the numpydoc sections, rendered
    cli = (site / "cli.html").read_text(encoding="utf-8")
    from cosim.cli import parser

    commands = next(a for a in parser()._actions if a.dest == "command").choices
    assert len(commands) >= 9
    for name in commands:  # a section per command, from the parser itself
        assert f'id="quadfmu-{name}"' in cli, name
    for option in ("--animate", "--system", "--speed", "--tolerance", "--scheduler"):
        assert option in cli, option


# ------------------------------------------------------------------------------------ in a browser
@pytest.fixture(scope="module")
def browser():
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not Path(p).is_file()]
    if missing:
        why = f"{' and '.join(missing)} missing (Debian: apt-get install chromium chromium-driver)"
        if IN_CI:
            pytest.fail(f"the browser test must run in CI: {why}")
        pytest.skip(why)
    webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-quic", "--window-size=1280,900"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def served(site):
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(site))
    handler.log_message = lambda *args: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


IMAGES_LOADED = """
const images = Array.from(document.images);
return [images.length, images.filter(i => i.complete && i.naturalWidth > 0).length,
        images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src)];
"""


@pytest.mark.parametrize("page", ["index.html", "notebooks/paper_mission.html"])
def test_a_browser_loads_the_page_with_its_figures_and_no_console_error(browser, served, page, tmp_path):
    from selenium.webdriver.support.ui import WebDriverWait

    browser.get(f"{served}/{page}")
    WebDriverWait(browser, 30).until(lambda d: d.execute_script(
        "return document.readyState === 'complete' && Array.from(document.images).every(i => i.complete)"))
    total, loaded, broken = browser.execute_script(IMAGES_LOADED)
    assert total >= 1 and loaded == total, broken
    shot = tmp_path / (page.replace("/", "_").replace(".html", ".png"))
    assert browser.save_screenshot(str(shot)) and shot.stat().st_size > 10_000
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == [], errors
    if page == "index.html":  # the video's metadata loads: the browser can play the MP4
        WebDriverWait(browser, 30).until(lambda d: d.execute_script(
            "const v = document.querySelector('video'); return v && (v.readyState >= 1 || v.error !== null)"))
        assert browser.execute_script("return document.querySelector('video').error") is None
