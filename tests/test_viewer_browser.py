"""The HTML viewer in a real browser (headless Chromium through selenium, a
1280 x 720 viewport): it loads without console errors, the slider changes the
picture, play advances the step, the hover readout equals the record, the
comparison pages draw every record and fit the window, the timeline's markers
jump to their step, the PNG button writes a file, the colour scales switch and
say so, and an area from GeoJSON reads out lon/lat. Screenshots go to build/browser/."""

import io
import re
import time
from pathlib import Path

import numpy as np
import pytest

from uavsearch.replay.browser import find_browser

if find_browser() is None:
    pytest.skip("browser tests skipped: chromium and chromium-driver are not installed "
                "(make test installs them with apt; see build/apt.log)", allow_module_level=True)
pytest.importorskip("selenium", reason="browser tests skipped: selenium is not installed (pip install -e .[dev])")

from PIL import Image, ImageChops  # noqa: E402
from selenium.webdriver.common.actions.action_builder import ActionBuilder  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402
from selenium.webdriver.support.ui import Select  # noqa: E402

import uavsearch as us  # noqa: E402
from uavsearch.replay import Record, write_html  # noqa: E402
from uavsearch.replay.browser import headless_chrome, open_viewer, set_viewport  # noqa: E402
from uavsearch.replay.html import ABS_ERROR, REL_ERROR  # noqa: E402

# One worker runs this module (pytest-xdist --dist loadgroup): its module fixtures are computed once.
pytestmark = pytest.mark.xdist_group("viewer_browser")

SHOTS = Path(__file__).resolve().parents[1] / "build" / "browser"
SHOTS.mkdir(parents=True, exist_ok=True)  # any test may save a picture first (xdist splits them)
FAST = {"planner.horizon": 6, "igafa.n_p": 12, "igafa.n_it": 6}


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    d = tmp_path_factory.mktemp("viewer")
    a = us.run_mission(us.Scenario.paper(), "csmtpe", 0, steps=24, options=FAST, record_to=d / "a.npz").record_path
    b = us.run_mission(us.Scenario.paper(), "greedy", 0, steps=30, record_to=d / "b.npz").record_path
    c = us.run_mission(us.Scenario.paper(), "parallel", 0, steps=20, record_to=d / "c.npz").record_path
    return {"a": (Record.load(a), write_html(a, d / "a.html")),
            "ab": ((Record.load(a), Record.load(b)), write_html([a, b], d / "ab.html")),
            "abc": ((Record.load(a), Record.load(b), Record.load(c)), write_html([a, b, c], d / "abc.html"))}


W, H = 1280, 720


@pytest.fixture(scope="module")
def downloads(tmp_path_factory):
    return tmp_path_factory.mktemp("downloads")


@pytest.fixture(scope="module")
def browser(downloads):
    d = headless_chrome(W, H, downloads=downloads)
    yield d
    d.quit()


@pytest.fixture
def viewer(browser, pages):
    def load(name):
        set_viewport(browser, W, H)
        open_viewer(browser, pages[name][1])
        browser.get_log("browser")  # start each test with an empty console
        return pages[name][0]

    return load


def _png(element) -> Image.Image:
    return Image.open(io.BytesIO(element.screenshot_as_png)).convert("RGB")


def _changed_pixels(a: Image.Image, b: Image.Image) -> int:
    return int(np.count_nonzero(np.asarray(ImageChops.difference(a, b)).sum(axis=2)))


def _step(browser) -> int:
    return int(browser.execute_script("return window.uavViewer.state.step"))


def _errors(browser) -> list:
    return [e for e in browser.get_log("browser") if e.get("level") == "SEVERE"]


def test_the_page_loads_without_console_errors(browser, pages):
    rec, html = pages["a"]
    open_viewer(browser, html)
    assert _errors(browser) == []
    canvases = browser.find_elements(By.CSS_SELECTOR, "#runs canvas.map")
    assert [c.get_attribute("id") for c in canvases] == ["map-0-prob", "map-0-certainty", "map-0-response"]
    assert browser.find_element(By.ID, "step").get_attribute("max") == str(rec.steps_run)
    assert "csmtpe on paper, seed 0" in browser.find_element(By.ID, "title").text
    SHOTS.mkdir(parents=True, exist_ok=True)
    browser.execute_script("window.uavViewer.setStep(arguments[0])", rec.steps_run)
    browser.save_screenshot(str(SHOTS / "viewer.png"))


def test_moving_the_slider_changes_the_drawn_frame(browser, viewer):
    viewer("a")
    canvas = browser.find_element(By.ID, "map-0-certainty")
    before = _png(canvas)
    slider = browser.find_element(By.ID, "step")
    slider.click()  # the middle of the track
    middle = _step(browser)
    assert 0 < middle
    slider.send_keys(Keys.HOME)
    assert _step(browser) == 0
    at_start = _png(canvas)
    assert _changed_pixels(before, at_start) == 0  # back to step 0: the same picture
    for _ in range(6):
        slider.send_keys(Keys.ARROW_RIGHT)
    assert _step(browser) == 6 and browser.find_element(By.ID, "step-label").text.startswith("step 6 /")
    after = _png(canvas)
    assert _changed_pixels(at_start, after) > 500
    after.save(SHOTS / "slider-step6.png")
    assert _errors(browser) == []


def test_play_advances_the_step_and_pause_stops_it(browser, viewer):
    rec = viewer("a")
    Select(browser.find_element(By.ID, "speed")).select_by_value("20")
    play = browser.find_element(By.ID, "play")
    play.click()
    assert play.text == "pause"
    time.sleep(0.6)
    moving = _step(browser)
    assert moving >= 3
    play.click()
    stopped = _step(browser)
    time.sleep(0.3)
    assert _step(browser) == stopped and play.text == "play"
    # Playing on to the end stops at the last step.
    browser.execute_script("window.uavViewer.setStep(arguments[0] - 2)", rec.steps_run)
    play.click()
    time.sleep(0.6)
    assert _step(browser) == rec.steps_run and play.text == "play"
    assert _errors(browser) == []


def _hover(browser, canvas, x, y, grid):
    """Move the mouse over the point (x, y), metres, of a map canvas (to the
    nearest viewport pixel: within half a pixel of the point)."""
    r = browser.execute_script("const r = arguments[0].getBoundingClientRect(); return [r.left, r.top, r.width, r.height];",
                               canvas)
    px = r[0] + x / grid["width"] * r[2]
    py = r[1] + (1 - y / grid["height"]) * r[3]
    actions = ActionBuilder(browser)
    actions.pointer_action.move_to_location(int(round(px)), int(round(py)))
    actions.perform()


def _close(shown: float, true: float, top: float) -> bool:
    return abs(shown - true) <= REL_ERROR * abs(true) + ABS_ERROR * top * 1.000001


def test_the_hover_readout_equals_the_record(browser, viewer):
    rec = viewer("a")
    g, k = rec.grid, min(12, rec.steps_run)
    browser.find_element(By.ID, "step").send_keys(Keys.HOME)
    for _ in range(k):
        browser.find_element(By.ID, "step").send_keys(Keys.ARROW_RIGHT)
    # A cell the search has seen: the most certain mission cell at step k, and the
    # probability cell of highest p.
    mrow, mcol = np.unravel_index(np.argmax(rec["certainty"][k]), rec["certainty"][k].shape)
    frow, fcol = np.unravel_index(np.argmax(rec["prob"][k]), rec["prob"][k].shape)
    cases = [(rec["prob"], "map-0-prob", (fcol + 0.5) * g["l_t"], (frow + 0.5) * g["l_t"]),
             # inside a quarter of the mission cell: away from the edges of its probability cells
             (rec["certainty"], "map-0-certainty", (mcol + 0.25) * g["l_u"], (mrow + 0.25) * g["l_u"])]
    for _, canvas_id, x, y in cases:
        canvas = browser.find_element(By.ID, canvas_id)
        _hover(browser, canvas, x, y, g)
        line = browser.find_element(By.CSS_SELECTOR, "#readout .line")
        d = {key: line.get_attribute(f"data-{key}") for key in ("step", "frow", "fcol", "mrow", "mcol", "p", "chi", "psi")}
        fr, fc, mr, mc = int(d["frow"]), int(d["fcol"]), int(d["mrow"]), int(d["mcol"])
        assert int(d["step"]) == k
        assert (fr, fc) == (int(y // g["l_t"]), int(x // g["l_t"])) and (mr, mc) == (int(y // g["l_u"]), int(x // g["l_u"]))
        for key, arr, cell in (("p", "prob", (fr, fc)), ("chi", "certainty", (mr, mc)), ("psi", "response", (mr, mc))):
            true = float(rec[arr][k][cell])
            assert _close(float(d[key]), true, float(rec[arr].max())), (key, d[key], true)
        text = line.text
        assert f"step {k}" in text
        assert f"probability cell row {fr}, col {fc}" in browser.find_element(By.CSS_SELECTOR, "#readout .where").text
        sign, number = re.search(r"\bp ([=<]) ([-+.e0-9]+) ", text).groups()
        true_p, top = float(rec["prob"][k][fr, fc]), float(rec["prob"].max())
        if sign == "<":  # below float16's smallest step
            assert 0 < true_p < float(number) * 1.001
        else:  # four significant digits of the stored value
            assert abs(float(number) - true_p) <= 1e-3 * true_p + ABS_ERROR * top * 1.000001
    assert _errors(browser) == []


def test_layer_toggles_hide_maps_and_overlays(browser, viewer):
    viewer("a")
    browser.execute_script("window.uavViewer.setStep(15)")
    canvas = browser.find_element(By.ID, "map-0-prob")
    with_paths = _png(canvas)
    browser.find_element(By.ID, "layer-paths").click()
    assert _changed_pixels(with_paths, _png(canvas)) > 50
    browser.find_element(By.ID, "layer-paths").click()
    assert _changed_pixels(with_paths, _png(canvas)) == 0
    browser.find_element(By.ID, "layer-response").click()
    assert not browser.find_element(By.ID, "map-0-response").is_displayed()
    assert _errors(browser) == []


def test_the_comparison_page_draws_both_records_in_step(browser, viewer):
    (a, b) = viewer("ab")
    ids = [c.get_attribute("id") for c in browser.find_elements(By.CSS_SELECTOR, "#runs canvas.map")]
    assert ids == [f"map-{r}-{m}" for r in (0, 1) for m in ("prob", "certainty", "response")]
    last = max(a.steps_run, b.steps_run)
    assert browser.find_element(By.ID, "step").get_attribute("max") == str(last)
    browser.execute_script("window.uavViewer.setStep(12)")
    shots = [_png(browser.find_element(By.ID, f"map-{r}-certainty")) for r in (0, 1)]
    for s in shots:  # each drawn: many colours, not a blank canvas
        assert len(s.getcolors(1 << 16) or range(1 << 16)) > 20
    assert _changed_pixels(*shots) > 500  # two different searches
    status = [browser.find_element(By.ID, f"status-{r}").text for r in (0, 1)]
    assert status[0].startswith("step 12:") and status[1].startswith("step 12:")
    # Beyond the shorter record's end it rests on its last step, and says so.
    browser.execute_script("window.uavViewer.setStep(arguments[0])", last)
    short = 0 if a.steps_run < b.steps_run else 1
    assert f"ended at step {min(a.steps_run, b.steps_run)}" in browser.find_element(By.ID, f"status-{short}").text
    _hover(browser, browser.find_element(By.ID, "map-1-certainty"), 2025.0, 1525.0, a.grid)
    lines = browser.find_elements(By.CSS_SELECTOR, "#readout .line")
    assert [line.get_attribute("data-run") for line in lines] == ["0", "1"]
    for r, (rec, line) in enumerate(zip((a, b), lines)):
        i = min(last, rec.steps_run)
        assert _close(float(line.get_attribute("data-chi")), float(rec["certainty"][i][15, 20]),
                      max(float(a["certainty"].max()), float(b["certainty"].max())))
    browser.execute_script("window.uavViewer.setStep(20)")
    browser.save_screenshot(str(SHOTS / "compare.png"))
    assert _errors(browser) == []


def test_the_viewer_greys_masked_cells(browser, tmp_path):
    """On the coast preset, a masked cell (land, east) is drawn grey and a free one is not."""
    r = us.run_mission(us.load_scenario("coast"), "greedy", 0, steps=3, record_to=tmp_path / "c.npz").record_path
    open_viewer(browser, write_html(r, tmp_path / "c.html"))
    pixel = """const c = document.getElementById('map-0-prob'), w = parseFloat(c.style.width), h = parseFloat(c.style.height);
               const k = c.width / w, x = arguments[0] / 5000 * w, y = h - arguments[1] / 4000 * h;
               return Array.from(c.getContext('2d').getImageData(Math.round(x * k), Math.round(y * k), 1, 1).data);"""
    land = browser.execute_script(pixel, 4850.0, 2050.0)
    sea = browser.execute_script(pixel, 2050.0, 1050.0)
    assert land[:3] == [150, 150, 150], land
    assert sea[:3] != [150, 150, 150], sea


# --- the layout, the timeline, PNG export, colour scales, lon/lat ------------------------------------

def _boxes(browser) -> list[dict]:
    """The shown maps' boxes in the viewport, and whether the page scrolls."""
    return browser.execute_script("""
      const out = [...document.querySelectorAll('#runs canvas.map')].filter(c => c.offsetParent !== null).map(c => {
        const r = c.getBoundingClientRect(); return {id: c.id, left: r.left, top: r.top, right: r.right, bottom: r.bottom,
        width: r.width}; });
      const d = document.documentElement;
      return {maps: out, scroll: [d.scrollWidth, d.scrollHeight], view: [innerWidth, innerHeight]};""")


def _inside(box, view) -> bool:
    return box["left"] >= 0 and box["top"] >= 0 and box["right"] <= view[0] and box["bottom"] <= view[1]


@pytest.mark.parametrize("name,maps", [("ab", ["prob", "certainty", "response"]), ("abc", ["prob", "certainty"])])
def test_two_and_three_records_fill_1280x720_without_scrolling(browser, viewer, name, maps):
    recs = viewer(name)
    got = _boxes(browser)
    assert got["view"] == [W, H] and got["scroll"] == [W, H]  # nothing below the fold, nothing to the side
    assert [b["id"] for b in got["maps"]] == [f"map-{r}-{m}" for r in range(len(recs)) for m in maps]
    for b in got["maps"]:
        assert _inside(b, got["view"]) and b["width"] >= 280, b
    # Every record in a column of its own (three records), or a row (two records of three maps).
    lefts = {r: {round(b["left"]) for b in got["maps"] if b["id"].startswith(f"map-{r}-")} for r in range(len(recs))}
    if name == "abc":
        assert all(len(v) == 1 for v in lefts.values()) and len(set().union(*lefts.values())) == 3
    # The timeline and the colour bars of the maps shown are on the screen too.
    for el in ["timeline", *[f"bar-{m}" for m in maps]]:
        r = browser.execute_script("const r = document.getElementById(arguments[0]).getBoundingClientRect();"
                                   "return {left: r.left, top: r.top, right: r.right, bottom: r.bottom};", el)
        assert _inside(r, got["view"]), (el, r)
    browser.execute_script("window.uavViewer.setStep(12)")
    browser.save_screenshot(str(SHOTS / f"{name}-1280x720.png"))
    # All three maps of three records still fit (smaller); a larger window gives larger maps.
    if name == "abc":
        browser.find_element(By.ID, "layer-response").click()
        got = _boxes(browser)
        assert len(got["maps"]) == 9 and got["scroll"] == [W, H] and all(_inside(b, got["view"]) for b in got["maps"])
        browser.find_element(By.ID, "layer-response").click()
    set_viewport(browser, 1920, 1080)
    browser.execute_script("window.dispatchEvent(new Event('resize'))")
    time.sleep(0.3)
    big = _boxes(browser)
    assert big["scroll"] == [1920, 1080] and all(_inside(b, big["view"]) for b in big["maps"])
    assert min(b["width"] for b in big["maps"]) >= 1.3 * 280
    assert _errors(browser) == []


def test_the_timeline_markers_jump_to_their_step(browser, viewer):
    recs = viewer("abc")
    marks = browser.find_elements(By.CSS_SELECTOR, "#timeline .mark")
    finds = sorted((r, f) for r, rec in enumerate(recs) for f in set(rec.found_step) if f is not None)
    locks = sorted((r, int(rec["step"][i])) for r, rec in enumerate(recs) for i, u in zip(*np.nonzero(rec["false_locks"] >= 0)))
    got = sorted((int(m.get_attribute("data-run")), int(m.get_attribute("data-step")), m.get_attribute("data-kind"))
                 for m in marks)
    assert got == sorted([(r, f, "find") for r, f in finds] + [(r, k, "lock") for r, k in locks])
    assert finds, "the records should find something for this test to mean anything"
    browser.execute_script("window.uavViewer.setStep(0)")
    for m in marks:
        m.click()
        step = int(m.get_attribute("data-step"))
        assert _step(browser) == step
        run = int(m.get_attribute("data-run"))
        if m.get_attribute("data-kind") == "find":  # the status of that record now counts the find
            assert f"step {step}:" in browser.find_element(By.ID, f"status-{run}").text
        centre = "const r = arguments[0].getBoundingClientRect(); return r.left + r.width / 2;"
        cursor = browser.execute_script(centre, browser.find_element(By.ID, "timeline-cursor"))
        assert abs(cursor - browser.execute_script(centre, m)) <= 1.5  # the cursor stands on the marker
    # A click elsewhere on the timeline jumps to the step under the pointer.
    canvas = browser.find_element(By.ID, "timeline-canvas")
    x = browser.execute_script("return window.uavViewer.state.maxStep")
    target = browser.execute_script("""const c = arguments[0].getBoundingClientRect(),
        s = document.getElementById('step').getBoundingClientRect(); return [s.left + 7 + (s.width - 14) * 0.5, c.top + 8];""",
                                    canvas)
    actions = ActionBuilder(browser)
    actions.pointer_action.move_to_location(int(round(target[0])), int(target[1])).click()
    actions.perform()
    assert abs(_step(browser) - x / 2) <= 1
    assert _errors(browser) == []


def test_the_png_button_and_the_s_key_save_the_view(browser, viewer, downloads):
    viewer("ab")
    browser.execute_script("window.uavViewer.setStep(12)")
    browser.find_element(By.ID, "png").click()
    browser.execute_script("window.uavViewer.setStep(20)")
    browser.find_element(By.TAG_NAME, "body").send_keys("s")
    want = [downloads / "csmtpe-vs-greedy-on-paper-seed-0-step12.png", downloads / "csmtpe-vs-greedy-on-paper-seed-0-step20.png"]
    end = time.monotonic() + 10
    while time.monotonic() < end and not all(p.exists() and p.stat().st_size for p in want):
        time.sleep(0.1)
    shots = []
    for p in want:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        with Image.open(p) as im:
            assert im.size == (2 * W, 2 * H)  # twice the page's pixels
            shots.append(im.convert("RGB"))
    # The first map is in the file where it is on the page, drawn (many colours), and the two steps differ.
    r = browser.find_element(By.ID, "map-0-certainty").rect
    box = tuple(int(2 * v) for v in (r["x"], r["y"], r["x"] + r["width"], r["y"] + r["height"]))
    assert len(shots[0].crop(box).getcolors(1 << 20) or range(1 << 20)) > 50
    assert _changed_pixels(shots[0].crop(box), shots[1].crop(box)) > 2000
    shots[1].save(SHOTS / "export.png")
    assert _errors(browser) == []


def test_colour_scales_per_map_all_steps_per_step_or_log(browser, viewer):
    (a, b) = viewer("ab")
    browser.execute_script("window.uavViewer.setStep(20)")
    canvas = browser.find_element(By.ID, "map-0-prob")
    before = _png(canvas)
    text = lambda key: browser.find_element(By.ID, f"bar-{key}-text").text  # noqa: E731
    assert text("prob").startswith("square root, 0 to ") and text("prob").endswith("over all steps")
    Select(browser.find_element(By.ID, "scale-prob")).select_by_value("step")
    top = max(float(r["prob"][min(20, len(r) - 1)].max()) for r in (a, b))
    shown = browser.execute_script("return window.uavViewer.scaleAt('prob', 20).hi")
    assert abs(shown - top) <= 1e-3 * top and text("prob").endswith("at this step")
    assert _changed_pixels(before, _png(canvas)) > 1000  # brighter: the same map on a shorter scale
    Select(browser.find_element(By.ID, "scale-prob")).select_by_value("log")
    assert text("prob").startswith("log10, 4 decades")
    Select(browser.find_element(By.ID, "scale-prob")).select_by_value("all")
    assert _changed_pixels(before, _png(canvas)) == 0
    assert _errors(browser) == []


def test_an_area_from_geojson_reads_out_lon_lat(browser, tmp_path):
    pytest.importorskip("pyproj")
    from uavsearch.geo import area_from_geojson, lon_lat

    ring = [[10.70, 59.90], [10.76, 59.90], [10.76, 59.93], [10.70, 59.93], [10.70, 59.90]]
    v = area_from_geojson({"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [ring]}})
    s = us.Scenario(name="oslo", area=v["area"], uavs=[[500.0, 500.0]], targets=[{"kind": "uniform"}], steps=3)
    r = us.run_mission(s, "greedy", 0, record_to=tmp_path / "g.npz").record_path
    set_viewport(browser, W, H)
    open_viewer(browser, write_html(r, tmp_path / "g.html"))
    # Longitude along the top of the maps, latitude along the right of the last one; metres on the left and bottom.
    shown = lambda m, side: browser.find_element(By.CSS_SELECTOR, f"#runs .panel[data-map={m}] .axis-{side}").is_displayed()  # noqa: E731
    assert all(shown(m, "top") and shown(m, "bottom") for m in ("prob", "certainty", "response"))
    assert shown("response", "right") and not shown("prob", "right") and shown("prob", "left")
    g = Record.load(r).grid
    for x, y in ((1234.0, 987.0), (0.3 * g["width"], 0.8 * g["height"])):
        _hover(browser, browser.find_element(By.ID, "map-0-prob"), x, y, g)
        where = browser.find_element(By.CSS_SELECTOR, "#readout .where")
        shown = [float(where.get_attribute("data-lon")), float(where.get_attribute("data-lat"))]
        px = g["width"] / browser.find_element(By.ID, "map-0-prob").rect["width"]  # metres per pixel: where the mouse is
        hx = float(browser.execute_script("return window.uavViewer.state.hover.x"))
        hy = float(browser.execute_script("return window.uavViewer.state.hover.y"))
        assert abs(hx - x) <= px and abs(hy - y) <= px
        lon, lat = lon_lat(v["area"]["geo"], hx, hy)
        assert abs(shown[0] - float(lon)) < 1e-7 and abs(shown[1] - float(lat)) < 1e-7
        assert "\u00b0E" in where.text and "\u00b0N" in where.text
    browser.save_screenshot(str(SHOTS / "geo.png"))
    assert _errors(browser) == []


def test_the_timing_harness_measures_playing_and_drawing(pages):
    """The harness of `python -m uavsearch.replay.bench` (which measures the speed; a test does not) runs."""
    from uavsearch.replay.bench import measure

    m = measure(pages["abc"][1], seconds=1.0, repeats=1, draw_frames=20)
    assert m["console_errors"] == 0 and m["steps"] == 30 and m["html_bytes"] > 100_000
    assert m["play_fps"] > 0 and m["draw_fps"] > 0 and m["frame_bound_fps"] > 0
    assert (m["window"], m["maps_shown"], m["arrangement"]) == ([1280, 720], 6, "columns") and m["map_px"] >= 280


def test_the_viewer_draws_the_links_of_a_step_with_comms(browser, tmp_path):
    s = us.Scenario.paper().replace(comms={"range": 2500.0, "p_loss": 0.3})
    path = us.run_mission(s, "greedy", 1, steps=12, record_to=tmp_path / "c.npz").record_path
    rec = Record.load(path)
    set_viewport(browser, W, H)
    open_viewer(browser, write_html(path, tmp_path / "c.html"))
    browser.get_log("browser")
    k = int(np.flatnonzero(rec["links"].any(axis=(1, 2)))[-1])
    browser.execute_script(f"window.uavViewer.setStep({k})")
    canvas = browser.find_element(By.CSS_SELECTOR, "canvas.map")
    on = _png(canvas)
    on.save(SHOTS / "links.png")
    browser.find_element(By.ID, "layer-links").click()
    off = _png(canvas)
    assert _changed_pixels(on, off) > 50, "the links layer draws lines between linked UAVs"
    assert not _errors(browser)
    # Without [comms] there is no links toggle.
    plain = us.run_mission(us.Scenario.paper(), "greedy", 1, steps=3, record_to=tmp_path / "p.npz").record_path
    open_viewer(browser, write_html(plain, tmp_path / "p.html"))
    assert not browser.find_elements(By.ID, "layer-links") and not _errors(browser)


def test_the_viewer_shows_one_uavs_own_maps_with_comms(browser, tmp_path):
    s = us.Scenario.paper().replace(comms={"range": 1500.0, "p_loss": 0.3})
    path = us.run_mission(s, "greedy", 1, steps=12, record_to=tmp_path / "c.npz").record_path
    rec = Record.load(path)
    own, shared, g = rec["own_certainty"], rec["certainty"], rec.grid
    # The step, UAV and mission cell where a UAV's own certainty differs most from the shared map.
    k, u, mrow, mcol = np.unravel_index(np.argmax(np.abs(own - shared[:, None])), own.shape)
    assert own[k, u, mrow, mcol] != shared[k, mrow, mcol], "the scenario loses readings"
    set_viewport(browser, W, H)
    open_viewer(browser, write_html(path, tmp_path / "c.html"))
    browser.get_log("browser")
    browser.execute_script(f"window.uavViewer.setStep({k})")
    whose = Select(browser.find_element(By.ID, "maps-of"))
    assert whose.first_selected_option.text == "shared maps"
    assert [o.text for o in whose.options] == ["shared maps"] + [f"UAV {i}'s own maps" for i in range(rec["own_prob"].shape[1])]
    canvas = browser.find_element(By.ID, "map-0-certainty")
    x, y = (mcol + 0.25) * g["l_u"], (mrow + 0.25) * g["l_u"]

    def read():
        _hover(browser, canvas, x, y, g)
        return float(browser.find_element(By.CSS_SELECTOR, "#readout .line").get_attribute("data-chi"))

    top = max(float(own.max()), float(shared.max()))
    before = _png(canvas)
    assert _close(read(), float(shared[k, mrow, mcol]), top)
    whose.select_by_value(str(u))
    after = _png(canvas)
    after.save(SHOTS / "own-maps.png")
    assert _changed_pixels(before, after) > 0, "UAV u's own certainty map is drawn"
    assert _close(read(), float(own[k, u, mrow, mcol]), top)
    assert f"UAV {u}'s own maps" in browser.find_element(By.ID, "status-0").text
    whose.select_by_value("-1")
    assert _close(read(), float(shared[k, mrow, mcol]), top)
    assert "shared maps" in browser.find_element(By.ID, "status-0").text
    assert not _errors(browser)
    # Without [comms] there is no choice of maps.
    plain = us.run_mission(us.Scenario.paper(), "greedy", 1, steps=3, record_to=tmp_path / "p.npz").record_path
    open_viewer(browser, write_html(plain, tmp_path / "p.html"))
    assert not browser.find_element(By.ID, "maps-of").is_displayed() and not _errors(browser)


def test_with_one_uavs_maps_the_others_are_drawn_where_it_last_heard_of_them(browser, tmp_path):
    s = us.Scenario.paper().replace(comms={"range": 1500.0, "p_loss": 0.3, "delay": 1})
    path = us.run_mission(s, "greedy", 1, steps=12, record_to=tmp_path / "c.npz").record_path
    rec = Record.load(path)
    cells, heard, when = rec["uav_cells"], rec["heard_cell"], rec["heard_step"]
    n = cells.shape[1]
    # A step and a UAV v whose news of another is stale and elsewhere than that UAV is.
    stale = [(k, v, u) for k in range(1, cells.shape[0]) for v in range(n) for u in range(n)
             if u != v and heard[k, v, u] != cells[k, u]]
    assert stale, "the scenario loses and delays messages"
    k, v, _ = stale[-1]
    set_viewport(browser, W, H)
    open_viewer(browser, write_html(path, tmp_path / "c.html"))
    browser.get_log("browser")
    browser.execute_script(f"window.uavViewer.setStep({k})")
    marks = lambda: browser.execute_script(f"return window.uavViewer.uavMarkers(0, {k})")  # noqa: E731
    # The shared maps: every UAV at its true cell.
    assert [(m["uav"], m["cell"], m["age"]) for m in marks()] == [(u, int(cells[k, u]), 0) for u in range(n)]
    canvas = browser.find_element(By.ID, "map-0-certainty")
    Select(browser.find_element(By.ID, "maps-of")).select_by_value(str(v))
    want = [(u, int(cells[k, u]), 0) if u == v else
            (u, int(heard[k, v, u]), -1 if when[k, v, u] < 0 else int(k - when[k, v, u])) for u in range(n)]
    assert [(m["uav"], m["cell"], m["age"]) for m in marks()] == want
    # Its path is drawn up to that news: the frame whose true cell is the cell heard.
    assert all(int(cells[m["frame"], m["uav"]]) == m["cell"] for m in marks() if m["age"] > 0)
    assert all(a >= 1 for u, _, a in want if u != v and a != -1), "a delay of 1: the news is a step old at least"
    shown = _png(canvas)
    shown.save(SHOTS / "heard.png")
    # The "heard" toggle puts them back at their true cells; only the markers change.
    browser.find_element(By.ID, "layer-heard").click()
    assert [(m["uav"], m["cell"], m["age"]) for m in marks()] == [(u, int(cells[k, u]), 0) for u in range(n)]
    assert _changed_pixels(shown, _png(canvas)) > 30, "the faded markers and their ages are drawn"
    browser.find_element(By.ID, "layer-heard").click()
    assert not _errors(browser)
    # A record made before heard_cell: the true cells, no toggle, no error.
    old = Record(rec.meta, {k: a for k, a in rec.arrays.items() if k not in ("heard_cell", "heard_step")})
    old.save(tmp_path / "old.npz")
    open_viewer(browser, write_html(tmp_path / "old.npz", tmp_path / "old.html"))
    browser.execute_script(f"window.uavViewer.showMapsOf({v}); window.uavViewer.setStep({k})")
    assert [m["cell"] for m in marks()] == [int(c) for c in cells[k]]
    assert not browser.find_elements(By.ID, "layer-heard") and not _errors(browser)
