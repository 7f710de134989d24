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
    (["replay", "REC", "REC", "REC", "--html", "x.html"], "one record or two"),
    (["replay", "REC", "--gif", "x.png"], "must end in .gif"),
    (["replay", "missing.npz", "--html", "x.html"], "record not found"),
    (["run", "--steps", "200", "--html", "out.txt"], "must end in .html"),
])
def test_cli_replay_errors(argv, message, recorded, capsys):
    argv = [str(recorded[1]) if a == "REC" else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and message in err[0]


def test_importing_the_package_picks_no_matplotlib_backend():
    code = ("import matplotlib, uavsearch, uavsearch.replay, uavsearch.plots.mission, uavsearch.plots.maps\n"
            "from uavsearch.replay import write_html, write_gif\n"
            "print(matplotlib.rcParams._get_backend_or_none())")
    env = {k: v for k, v in __import__("os").environ.items() if k != "MPLBACKEND"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "None"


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
    assert "step 2" in fig._suptitle.get_text()
    labels = [run["label"] for run in payload([path, other])["runs"]]
    assert labels == ["A: csmtpe (seed 3)", "B: greedy (seed 5)"]
    assert [run["label"] for run in payload([path])["runs"]] == ["csmtpe"]
