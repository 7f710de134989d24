"""Mission records (streamed, with metadata) and the replays made from them:
GIF, MP4, the HTML viewer's data, and the CLI commands."""

import json
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import uavsearch as us
from uavsearch.cli import main
from uavsearch.replay import Record, RecordError, render_html, write_gif, write_html
from uavsearch.replay.html import ABS_ERROR, REL_ERROR, decode_map, encode_map

FAST = {"planner.horizon": 6, "igafa.n_p": 12, "igafa.n_it": 6}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """One short mission, both streamed to disk and kept in memory."""
    path = tmp_path_factory.mktemp("rec") / "m.npz"
    r = us.run_mission(us.Scenario.paper(), "csmtpe", 3, steps=10, options=FAST, record=True, record_to=path)
    return r, path


def test_streamed_record_equals_the_in_memory_one_and_carries_its_metadata(recorded):
    r, path = recorded
    a, b = Record.load(path), r.record()
    assert set(a.arrays) == set(b.arrays)
    for k in a.arrays:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    assert len(a) == r.steps_run + 1 and list(a["step"]) == list(range(r.steps_run + 1))
    m = a.meta
    assert (m["method"], m["seed"], m["options"], m["package_version"]) == ("csmtpe", 3, FAST, us.__version__)
    assert m["steps_run"] == r.steps_run and m["step_limit"] == 10 and m["found_step"] == r.found_step
    # The scenario comes back from the file alone, options applied.
    assert a.scenario == r.scenario and a.scenario.planner.horizon == 6


def test_frames_agree_with_the_mission_result(recorded):
    r, path = recorded
    a = Record.load(path)
    np.testing.assert_array_equal(a["uav_cells"], r.trajectories)
    np.testing.assert_array_equal(a["targets"], r.target_trajectories)
    np.testing.assert_array_equal(a["found"], r.found_per_step[: len(a)])
    np.testing.assert_allclose(a["planning_ms"][1:], r.planning_ms)
    w = us.World(r.scenario, seed=3)
    np.testing.assert_array_equal(a["prob"][0], w.probability)  # step 0 is the start
    assert (a["planned"][0] < 0).all() and (a["planned"][1:] >= 0).any()
    # A planned path starts next to the UAV's previous cell (one move a step).
    nx = a.grid["nx"]
    first, prev = a["planned"][1:, :, 0], a["uav_cells"][:-1]
    ok = first >= 0
    assert np.all(np.maximum(abs(first // nx - prev // nx), abs(first % nx - prev % nx))[ok] <= 1)


def test_streaming_keeps_no_steps_in_memory(tmp_path):
    r = us.run_mission(steps=4, options=FAST, record_to=tmp_path / "s.npz")
    assert r.records == [] and r.start_record is None and r.record_path == tmp_path / "s.npz"
    m = us._core.Mission(us.Scenario.paper().replace(**FAST).to_json(), "greedy", 0, 3, True)
    m.step()
    assert len(m.take_records()) == 1 and m.take_records() == [] and m.result()["records"] == []
    assert [p.name for p in tmp_path.iterdir()] == ["s.npz"]  # no temporary files left


def test_alarms_without_false_alarms_are_on_targets_and_false_locks_add_up(tmp_path):
    s = us.Scenario.paper().replace(**{"sensing.p_false": 0.0})
    r = us.run_mission(s, "csmtpe", 0, steps=30, options=FAST, record_to=tmp_path / "a.npz")
    assert any(f is not None for f in r.found_step)  # a lock needs alarms
    a = Record.load(r.record_path)
    nx, l_u = a.grid["nx"], a.grid["l_u"]
    target_cells = (a["targets"][..., 1] // l_u).astype(int) * nx + (a["targets"][..., 0] // l_u).astype(int)
    alarms = 0
    for i in range(len(a)):
        cells = a["alarms"][i][a["alarms"][i] >= 0]
        assert set(cells.tolist()) <= set(target_cells[i].tolist())
        alarms += len(cells)
    assert alarms > 0
    # Frequent false alarms and a low lock threshold: a single false alarm locks.
    eager = us.Scenario.paper().replace(**{"sensing.p_thold": 0.005, "sensing.p_false": 0.9})
    r = us.run_mission(eager, "greedy", 1, steps=15, record_to=tmp_path / "b.npz")
    b = Record.load(r.record_path)
    assert r.false_locks > 0 and int((b["false_locks"] >= 0).sum()) == r.false_locks


def test_a_failed_mission_leaves_no_record(tmp_path):
    def boom(k, limit, found):
        if k == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        us.run_mission(steps=5, options=FAST, record_to=tmp_path / "x.npz", progress=boom)
    assert list(tmp_path.iterdir()) == []


def test_records_that_cannot_be_read(tmp_path):
    with pytest.raises(FileNotFoundError):
        Record.load(tmp_path / "none.npz")
    (tmp_path / "x.npz").write_text("not a zip")
    with pytest.raises(RecordError, match="not a mission record"):
        Record.load(tmp_path / "x.npz")
    np.savez(tmp_path / "old.npz", prob=np.zeros(3))
    with pytest.raises(RecordError, match="no metadata"):
        Record.load(tmp_path / "old.npz")


@given(st.lists(st.one_of(st.floats(0, 1, allow_subnormal=False), st.floats(0, 1e-7), st.just(0.0)),
                min_size=1, max_size=200),
       st.floats(1e-6, 1e3))
def test_stored_maps_keep_the_documented_precision(values, top):
    v = np.array(values) * top
    got = decode_map(encode_map(v, top), top, v.shape)
    assert np.all(np.abs(got - v) <= REL_ERROR * np.abs(v) + ABS_ERROR * top * (1 + 1e-9))
    assert np.array_equal(got == 0, v == 0)  # a stored 0 is an exact 0


def _page_data(html: str) -> dict:
    block = re.search(r'<script id="replay-data" type="application/json">(.*?)</script>', html, re.S).group(1)
    return json.loads(block.replace("<\\/", "</"))


def test_the_page_is_self_contained_and_holds_the_record(recorded):
    r, path = recorded
    html = render_html(Record.load(path))
    assert not re.search(r"https?://|\bsrc=|@import|fetch\(", html)  # nothing fetched when viewed
    data = _page_data(html)
    a = Record.load(path)
    run = data["runs"][0]
    assert run["step"] == a["step"].tolist() and run["uav_cells"] == a["uav_cells"].reshape(-1).tolist()
    for m in data["maps"]:
        got = decode_map(run["maps"][m["key"]], m["hi"], a[m["key"]].shape)
        v = a[m["key"]]
        assert np.all(np.abs(got - v) <= REL_ERROR * np.abs(v) + ABS_ERROR * m["hi"] * (1 + 1e-9))
        assert m["hi"] == pytest.approx(v.max())  # one colour scale per map, over every frame


def test_a_100_step_paper_mission_viewer_is_under_5_mb(tmp_path):
    # The first seed on which greedy runs the whole 100 steps (some target never found).
    for seed in range(20):
        r = us.run_mission(us.Scenario.paper(), "greedy", seed, record_to=tmp_path / "g.npz")
        if r.steps_run == 100:
            break
    assert r.steps_run == 100
    size = write_html(r.record_path, tmp_path / "g.html").stat().st_size
    assert 100_000 < size < 5_000_000


def test_gif_has_a_frame_per_step(recorded, tmp_path):
    from PIL import Image, ImageChops

    r, path = recorded
    gif = write_gif(Record.load(path), tmp_path / "m.gif", dpi=40)
    with Image.open(gif) as im:
        assert im.n_frames == r.steps_run + 1
        im.seek(0)
        first = im.convert("RGB")
        im.seek(im.n_frames - 1)
        assert ImageChops.difference(first, im.convert("RGB")).getbbox() is not None


def test_mp4(recorded, tmp_path):
    from uavsearch.replay import ffmpeg_path, write_mp4

    if ffmpeg_path() is None:
        pytest.skip("ffmpeg is not installed (make test installs it with apt): MP4 replays untested")
    r, path = recorded
    mp4 = write_mp4(Record.load(path), tmp_path / "m.mp4", dpi=40)
    head = mp4.read_bytes()[:12]
    assert head[4:8] == b"ftyp"
    probe = subprocess.run([ffmpeg_path(), "-i", str(mp4), "-map", "0:v:0", "-c", "copy", "-f", "null", "-"],
                           capture_output=True, text=True)
    frames = int(re.findall(r"frame=\s*(\d+)", probe.stderr)[-1])
    assert frames == r.steps_run + 1


def test_mp4_without_ffmpeg_says_so(monkeypatch, recorded, tmp_path, capsys):
    import uavsearch.replay.animate as animate

    monkeypatch.setattr(animate, "ffmpeg_path", lambda: None)
    assert main(["replay", str(recorded[1]), "--mp4", str(tmp_path / "m.mp4")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs ffmpeg, which is not installed" in err[0]


def test_cli_run_writes_the_replays_and_replay_compares_two(tmp_path, capsys):
    rec, html, gif = tmp_path / "a.npz", tmp_path / "a.html", tmp_path / "a.gif"
    argv = ["run", "paper", "--seed", "2", "--steps", "5", "--record", str(rec), "--html", str(html), "--gif", str(gif)]
    for k, v in FAST.items():
        argv += ["--set", f"{k}={v}"]
    assert main(argv) == 0
    assert rec.exists() and html.stat().st_size > 50_000 and gif.stat().st_size > 10_000
    greedy = tmp_path / "b.npz"
    assert main(["run", "paper", "--seed", "2", "--steps", "8", "--method", "greedy", "--record", str(greedy)]) == 0
    both = tmp_path / "ab.html"
    assert main(["replay", str(rec), str(greedy), "--html", str(both)]) == 0
    data = _page_data(both.read_text())
    assert [r["meta"]["method"] for r in data["runs"]] == ["csmtpe", "greedy"]
    assert [len(r["step"]) for r in data["runs"]] == [6, 9]
    out = capsys.readouterr().out
    assert str(both) in out and "html:" in out


def test_cli_run_replay_without_record_leaves_only_the_replay(tmp_path):
    html = tmp_path / "only.html"
    assert main(["run", "--steps", "3", "--method", "greedy", "--html", str(html)]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["only.html"]


@pytest.mark.parametrize("argv,message", [
    (["replay", "REC"], "nothing to write"),
    (["replay", "REC", "REC", "REC", "REC", "REC", "REC", "REC", "--html", "x.html"], "1 to 6 records"),
    (["replay", "REC", "--png-at", "3,99"], "--png-at '3,99': expected steps in [0, 10]"),
    (["replay", "REC", "--png-at", "a"], "expected steps in"),
    (["replay", "REC", "--maps", "p,q", "--html", "x.html"], "'q' is not a map"),
    (["replay", "REC", "--scale", "sqrt", "--html", "x.html"], "must be one of all, step, log"),
    (["replay", "REC", "--geojson", "x.kml"], "must end in .geojson or .json"),
    (["replay", "REC", "--gif", "x.png"], "must end in .gif"),
    (["replay", "missing.npz", "--html", "x.html"], "record not found"),
    (["run", "--steps", "200", "--html", "out.txt"], "must end in .html"),
])
def test_cli_replay_errors(argv, message, recorded, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = [str(recorded[1]) if a == "REC" else a for a in argv]
    assert main(argv) == 2
    assert list(tmp_path.iterdir()) == []  # refused before anything is written
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and message in err[0]


def test_importing_the_package_picks_no_matplotlib_backend():
    code = ("import matplotlib, uavsearch, uavsearch.replay, uavsearch.plots.mission, uavsearch.plots.maps\n"
            "from uavsearch.replay import write_html, write_gif\n"
            "print(matplotlib.rcParams._get_backend_or_none())")
    env = {k: v for k, v in __import__("os").environ.items() if k != "MPLBACKEND"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "None"


@pytest.mark.parametrize("loaded", [False, True])
def test_the_cli_draws_with_agg_and_loads_matplotlib_only_to_draw(loaded):
    # Another backend asked for by the environment, matplotlib loaded before the CLI runs or not.
    code = ("import sys\n" + ("import matplotlib\n" if loaded else "") +
            "from uavsearch.cli.app import main\n"
            "assert main(['--version']) in (0, None)\n"
            "print('matplotlib' in sys.modules)\n"
            "import matplotlib\n"
            "print(matplotlib.get_backend())")
    env = dict(__import__("os").environ, MPLBACKEND="TkAgg")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip().splitlines()[-2:] == [str(loaded), "Agg"]


def test_record_is_a_plain_npz(recorded):
    _, path = recorded
    with zipfile.ZipFile(path) as z:
        assert {"meta.npy", "prob.npy", "found_step.npy"} <= set(z.namelist())
    assert np.load(path)["prob"].shape[1:] == (80, 80)


def test_demo_writes_what_the_readme_says(tmp_path):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig8.png", "mission.html", "mission.npz", "mission.png"]
    assert Record.load(tmp_path / "mission.npz").method == "csmtpe"


def test_frame_figure_and_labels_name_what_differs(recorded, tmp_path):
    from uavsearch.replay import frame_figure
    from uavsearch.replay.html import payload

    r, path = recorded
    other = us.run_mission(steps=3, method="greedy", seed=5, record_to=tmp_path / "o.npz").record_path
    fig = frame_figure([path, other], step=2)
    assert len([ax for ax in fig.axes if ax.images]) == 6
    texts = [t.get_text() for t in fig.texts]
    assert "step 2 of 10" in texts and "A: csmtpe (seed 3)" in texts and "B: greedy (seed 5)" in texts
    labels = [run["label"] for run in payload([path, other])["runs"]]
    assert labels == ["A: csmtpe (seed 3)", "B: greedy (seed 5)"]
    assert [run["label"] for run in payload([path])["runs"]] == ["csmtpe"]


# --- several records, readable frames, PNG frames, colour scales, GeoJSON -------------------------

@pytest.fixture(scope="module")
def three(tmp_path_factory):
    """Three short missions of one seed: csmtpe (fast settings), greedy, parallel."""
    d = tmp_path_factory.mktemp("three")
    return [us.run_mission(us.Scenario.paper(), m, 0, steps=n, options=FAST if m == "csmtpe" else None,
                           record_to=d / f"{m}.npz").record_path
            for m, n in (("csmtpe", 8), ("greedy", 12), ("parallel", 10))]


def test_replay_shows_up_to_six_records_side_by_side(three, tmp_path):
    html = tmp_path / "abc.html"
    assert main(["replay", *map(str, three), "--html", str(html), "--scale", "log", "--maps", "p,psi"]) == 0
    data = _page_data(html.read_text())
    assert [r["label"] for r in data["runs"]] == ["A: csmtpe", "B: greedy", "C: parallel"]
    assert data["title"] == "csmtpe vs greedy vs parallel on paper, seed 0"
    assert data["scale"] == "log" and data["maps_shown"] == ["prob", "response"]
    assert [len(r["step"]) for r in data["runs"]] == [9, 13, 11]
    six = render_html([*three, *three])
    assert len(_page_data(six)["runs"]) == 6
    with pytest.raises(ValueError, match="1 to 6 records"):
        render_html([*three, *three, three[0]])


def test_frames_are_1280_wide_with_the_methods_the_step_and_the_kind_of_each_scale(three):
    from uavsearch.replay.animate import ReplayFigure

    rf = ReplayFigure(three[:2])
    rf.show(5)
    assert rf.rgb(100).shape == (720, 1280, 3)
    titles = [ax.get_title(loc="left") for ax in rf.fig.axes if ax.images]
    assert len(titles) == 6 and all("csmtpe" in t for t in titles[:3]) and all("greedy" in t for t in titles[3:])
    assert rf.step_text.get_text() == "step 5 of 12"
    labels = {k: cb.ax.get_xlabel() for k, cb in rf.bars.items()}
    assert labels == {"prob": "square root, over all steps", "certainty": "linear, over all steps",
                      "response": "linear, over all steps"}
    # Three records: p and chi (the maps that stay 280 px wide), the records in columns.
    rf3 = ReplayFigure(three)
    assert rf3.keys == ["prob", "certainty"] and len([ax for ax in rf3.fig.axes if ax.images]) == 6
    widths = {round(ax.get_position().width * 1280) for ax in rf3.fig.axes if ax.images}
    assert min(widths) >= 280


def test_per_step_and_log_scales_follow_the_step_and_say_so(three):
    from uavsearch.plots.mission import LOG_DECADES
    from uavsearch.replay.animate import ReplayFigure

    recs = [Record.load(p) for p in three[:2]]
    rf = ReplayFigure(recs, scale="step")
    for k in (3, 8):
        rf.show(k)
        rf.rgb(40)
        top = max(float(r["prob"][min(k, len(r) - 1)].max()) for r in recs)
        assert rf.norms["prob"].vmax == pytest.approx(top)  # this step's top, shared by the records
        assert rf.bars["prob"].ax.get_xlabel() == "square root, this step's range"
    log = ReplayFigure(recs, scale="log")
    hi = max(float(r["prob"].max()) for r in recs)
    assert log.norms["prob"].vmin == pytest.approx(hi * 10.0**-LOG_DECADES) and log.norms["prob"].vmax == pytest.approx(hi)
    assert log.bars["prob"].ax.get_xlabel() == f"log10, {LOG_DECADES} decades below the top of all steps"


def test_a_map_that_stays_zero_says_so(tmp_path):
    from uavsearch.plots.mission import map_scales

    r = us.run_mission(us.Scenario.paper(), "greedy", 0, steps=2, record_to=tmp_path / "z.npz")
    rec = Record.load(r.record_path)
    assert rec["response"].max() == 0  # nothing seen yet: no response anywhere
    s = map_scales(rec)["response"]
    assert s.constant and (s.lo, s.hi) == (0.0, 0.0) and s.kind("\u03c8") == "\u03c8 = 0 at every step"
    run = _page_data(render_html(rec))["maps"][2]
    assert (run["lo"], run["hi"]) == (0.0, 0.0)  # not "0 to 1e-12"


def test_png_frames_from_the_command_line(three, tmp_path):
    from PIL import Image, ImageChops

    out = tmp_path / "f.png"
    assert main(["replay", *map(str, three[:2]), "--png", str(out), "--png-at", "3,9"]) == 0
    files = [tmp_path / "f-step3.png", tmp_path / "f-step9.png"]
    assert sorted(tmp_path.iterdir()) == files
    with Image.open(files[0]) as a, Image.open(files[1]) as b:
        assert a.size == b.size == (2560, 1440)
        assert ImageChops.difference(a.convert("RGB"), b.convert("RGB")).getbbox() is not None
    one = tmp_path / "last.png"
    assert main(["replay", str(three[0]), "--png", str(one)]) == 0  # no --png-at: the last step, one file
    assert one.exists()


def test_geojson_of_a_plain_area_is_in_its_metres_and_says_so(three, tmp_path):
    out = tmp_path / "p.geojson"
    assert main(["replay", *map(str, three), "--geojson", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["type"] == "FeatureCollection" and "not longitude and latitude" in doc["uavsearch"]["coordinates"]
    kinds = [f["properties"].get("kind", f["properties"].get("role")) for f in doc["features"]]
    assert kinds[0] == "boundary" and doc["features"][0]["geometry"]["coordinates"] == [
        [[0.0, 0.0], [4000.0, 0.0], [4000.0, 4000.0], [0.0, 4000.0], [0.0, 0.0]]]
    recs = [Record.load(p) for p in three]
    assert kinds.count("uav_path") == 3 * 3 and kinds.count("target_path") == 3 * 2
    assert kinds.count("find") == sum(f is not None for r in recs for f in r.found_step)
    path0 = next(f for f in doc["features"] if f["properties"].get("kind") == "uav_path")
    assert path0["properties"]["record"] == "A: csmtpe"
    np.testing.assert_allclose(path0["geometry"]["coordinates"], recs[0].uav_xy()[:, 0])


def test_geojson_of_an_area_from_geojson_is_in_lon_lat(tmp_path):
    pyproj = pytest.importorskip("pyproj")
    from uavsearch.geo import area_from_geojson
    from uavsearch.replay.geojson import to_geojson

    ring = [[10.70, 59.90], [10.74, 59.90], [10.74, 59.92], [10.70, 59.92], [10.70, 59.90]]
    v = area_from_geojson({"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [ring]}})
    s = us.Scenario(name="oslo", area=v["area"], uavs=[[500.0, 500.0]], targets=[{"kind": "uniform"}], steps=3)
    r = us.run_mission(s, "greedy", 0, record_to=tmp_path / "g.npz")
    rec = Record.load(r.record_path)
    assert rec.grid["geo"] == v["area"]["geo"] and v["area"]["geo"]["origin"] == v["origin"]
    doc = to_geojson([rec])
    assert doc["uavsearch"]["coordinates"].startswith("longitude and latitude")
    outer = np.array(doc["features"][0]["geometry"]["coordinates"][0])
    assert np.allclose(outer.min(axis=0), [10.70, 59.90], atol=1e-6) and np.allclose(outer.max(axis=0), [10.74, 59.92], atol=1e-6)
    path = np.array(next(f for f in doc["features"] if f["properties"].get("kind") == "uav_path")["geometry"]["coordinates"])
    tr = pyproj.Transformer.from_crs("EPSG:4326", v["crs"], always_xy=True)
    x0, y0 = tr.transform(*v["origin"])
    x, y = tr.transform(path[:, 0], path[:, 1])
    np.testing.assert_allclose(np.stack([x - x0, y - y0], axis=1), rec.uav_xy()[:, 0], atol=0.01)  # 1 cm
