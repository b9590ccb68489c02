"""The review site in a real browser: headless Chromium, opened from the file system, offline.

Debian's ``chromium`` driven by Playwright (``.ci/run`` installs it). The site
is built once for the sample library; the tests then look at it as a reviewer
does: every take listed, filtered to the failing ones, the failing take of
``cross`` opened, its finding clicked (the video seeks to the finding's first
frame), the blend-space map with its failing cells, each linking to a blend's
video. Screenshots are saved in the test's folder.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from conftest import GESTURES

CHROMIUM = os.environ.get("GESTURELAB_CHROMIUM", "/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


def _why_no_browser() -> str | None:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install playwright)"
    if not (os.path.isfile(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        return f"no chromium at {CHROMIUM} (apt-get install chromium, or set GESTURELAB_CHROMIUM)"
    from gesturelab.simulate.render import gl
    from gesturelab.simulate.render.exceptions import GLUnavailableError

    try:
        why = gl.probe_backend(gl.choose_backend())
    except GLUnavailableError as e:
        why = str(e)
    return None if why is None else f"no offscreen OpenGL to render the videos: {why}"


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    why = _why_no_browser()
    if why is not None:
        pytest.skip(why)
    from gesturelab.simulate.cli import main

    out = tmp_path_factory.mktemp("review")
    # The sample library fails (the blend region of cross): exit code 1. A 3-point blend grid
    # (0, 0.5, 1) keeps the failing middle of cross and renders fewer blend videos.
    assert main(["report", str(GESTURES), "--out", str(out), "--size", "320x240",
                 "--blend-grid", "3"]) == 1
    return out


@pytest.fixture(scope="module")
def browser(site):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


@pytest.fixture
def page(browser, site):
    """A page whose every request off the file system is refused (and remembered)."""
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000})
    asked: list[str] = []

    def route(r):
        if r.request.url.startswith("file://"):
            r.continue_()
        else:
            asked.append(r.request.url)
            r.abort()
    ctx.route("**/*", route)
    pg = ctx.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    yield pg
    assert asked == [], f"the site asked the network for {asked}"
    assert errors == [], f"script errors: {errors}"
    ctx.close()


def _visible_takes(pg) -> list[str]:
    return pg.eval_on_selector_all("#takes tbody tr:not([hidden]) td:nth-child(4) a",
                                   "els => els.map(e => e.textContent)")


def test_the_library_lists_every_take_and_filters_to_the_failing_one(site, page, tmp_path):
    page.goto((site / "index.html").as_uri())
    samples = sorted(p.stem for p in GESTURES.rglob("*.gst"))
    assert sorted(_visible_takes(page)) == samples
    assert page.text_content("#shown") == f"{len(samples)} of {len(samples)} takes shown"
    page.screenshot(path=str(tmp_path / "library.png"), full_page=True)
    page.select_option("#filter-verdict", "fail")
    assert _visible_takes(page) == ["cross_fast_over"]
    page.select_option("#filter-verdict", "")
    page.select_option("#filter-check", "blend")
    assert _visible_takes(page) == ["cross_fast_over"]
    page.select_option("#filter-check", "")
    page.select_option("#filter-gesture", "b_25")
    assert sorted(_visible_takes(page)) == sorted(p.stem for p in (GESTURES / "b_25").glob("*.gst"))


def test_the_table_sorts_by_a_column(site, page):
    page.goto((site / "index.html").as_uri())
    page.click("#takes th:nth-child(6)")  # frames, ascending
    frames = page.eval_on_selector_all("#takes tbody tr td:nth-child(6)",
                                       "els => els.map(e => parseInt(e.textContent))")
    assert frames == sorted(frames)
    page.click("#takes th:nth-child(6)")
    frames = page.eval_on_selector_all("#takes tbody tr td:nth-child(6)",
                                       "els => els.map(e => parseInt(e.textContent))")
    assert frames == sorted(frames, reverse=True)


def test_clicking_the_finding_of_cross_seeks_its_video_to_the_first_frame(site, page, tmp_path):
    page.goto((site / "index.html").as_uri())
    page.select_option("#filter-verdict", "fail")
    page.click("#takes tbody tr:not([hidden]) td:nth-child(4) a")
    assert page.url.endswith("take-cross_fast_over.html")
    finding = page.locator("ul.findings li.finding").first
    first = int(finding.get_attribute("data-first"))
    last = int(finding.get_attribute("data-last"))
    vid = finding.get_attribute("data-video")
    assert first > 0
    page.wait_for_function(f"document.getElementById('{vid}').readyState >= 1")
    fps = float(page.get_attribute(f"#{vid}", "data-fps"))
    assert page.evaluate(f"document.getElementById('{vid}').currentTime") == 0
    # Where the seek goes (read as it starts: once it is done the video plays on).
    page.evaluate(f"""() => {{ window._seeked = false;
        document.getElementById('{vid}').addEventListener('seeking',
            () => {{ window._seeked = document.getElementById('{vid}').currentTime; }},
            {{once: true}}); }}""")
    finding.click()
    page.wait_for_function("window._seeked !== false")
    seeked = page.evaluate("window._seeked")
    assert int(seeked * fps) == first  # the frame shown is the finding's first
    page.wait_for_timeout(300)
    now = page.evaluate(f"document.getElementById('{vid}').currentTime")
    assert first / fps <= now <= (last + 1) / fps + 1e-6  # and it plays within its range
    assert page.evaluate(f"document.getElementById('{vid}').error") is None
    page.screenshot(path=str(tmp_path / "take.png"), full_page=True)
    # ... and it plays the finding's frames, then stops at its last one
    page.wait_for_function(f"document.getElementById('{vid}').paused", timeout=20_000)
    end = page.evaluate(f"document.getElementById('{vid}').currentTime")
    assert (last + 1) / fps <= end <= (last + 1) / fps + 0.5


def test_the_timeline_seeks_too(site, page):
    page.goto((site / "take-cross_fast_over.html").as_uri())
    span = page.locator(".timeline .span").first
    first = int(span.get_attribute("data-first"))
    vid = span.get_attribute("data-video")
    page.wait_for_function(f"document.getElementById('{vid}').readyState >= 1")
    fps = float(page.get_attribute(f"#{vid}", "data-fps"))
    span.click()
    page.wait_for_function(f"document.getElementById('{vid}').currentTime >= {first / fps}")


def test_the_blend_space_map_shows_failing_cells_linking_to_their_videos(site, page, tmp_path):
    page.goto((site / "index.html").as_uri())
    page.click("a.gesture-link:text-is(\"cross\")")
    assert page.url.endswith("gesture-cross.html")
    cells = page.locator(".blendmap td.cell")
    assert cells.count() == 9  # 3 x 3 samples of speed x height
    failing = page.locator(".blendmap td.cell.fail a.failing")
    assert failing.count() == page.locator(".blendmap td.cell.fail").count() > 0
    assert page.locator(".blendmap td.cell.recorded").count() == 4
    page.screenshot(path=str(tmp_path / "gesture.png"), full_page=True)
    failing.first.click()
    assert "blend-cross_" in page.url
    page.wait_for_function("document.getElementById('blend-video').readyState >= 1")
    assert page.evaluate("document.getElementById('blend-video').duration") > 0


def test_screenshots_for_the_issue(tmp_path_factory, request):
    """Where the screenshots are, for a person to look at (GESTURELAB_SCREENSHOTS=DIR copies)."""
    where = os.environ.get("GESTURELAB_SCREENSHOTS")
    if not where:
        pytest.skip("set GESTURELAB_SCREENSHOTS=DIR to collect the screenshots")
    base = Path(str(tmp_path_factory.getbasetemp()))
    shots = sorted(base.rglob("*.png"))
    shots = [p for p in shots if p.parent.name.startswith("test_") and "media" not in p.parts]
    assert shots
    os.makedirs(where, exist_ok=True)
    for p in shots:
        shutil.copy(p, Path(where) / f"site_{p.stem}.png")
