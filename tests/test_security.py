"""Issue 18, security: nothing runs that the user did not ask for (a module in
the current folder never shadows a library), nothing is written outside the
folder given (default names from sanitised text), the viewer's data cannot
break out of its script block (the classic payloads), and TOML is written by
a library (no value adds a key)."""

import html
import json
import re
import subprocess
import sys
import tomllib

import pytest
from hypothesis import given, strategies as st

import uavsearch as us
from uavsearch.cli import main
from uavsearch.replay import Record
from uavsearch.replay.html import render_html

FAST = ["--set", "planner.horizon=3", "--set", "igafa.n_p=4", "--set", "igafa.n_it=1"]

#: The classic payloads for text that lands in an HTML page (and its script block).
PAYLOADS = [
    "<!--<script>", "<!--", "-->", "<script>alert(1)</script>", "</script><script>alert(1)</script>",
    "</SCRIPT >", "</sCrIpT\t>", "<script", "<img src=x onerror=alert(1)>", '"><svg onload=alert(1)>',
    "'\"><iframe src=javascript:alert(1)>", "<![CDATA[", "]]>", "&lt;&#x3C;&amp;", "\u2028\u2029",
    "${alert(1)}", "`${1}`", "</title><script>alert(1)</script>", "<!--<script>-->", "<!DOCTYPE html>",
    "<style>*{display:none}</style>", "\\u003c/script\\u003e", "a\x00b", "😀<!--",
]


def _sh(*argv, cwd, timeout=240):
    """The command line in a fresh interpreter that puts nothing of the
    current folder on sys.path itself (-P), as the console script runs."""
    return subprocess.run([sys.executable, "-P", "-m", "uavsearch.cli", *argv], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout)


def test_a_module_in_the_current_folder_never_shadows_a_library(tmp_path):
    pytest.importorskip("pandas")
    (tmp_path / "pandas.py").write_text("open('SHADOWED', 'w').write('pandas.py ran')\nraise SystemExit('fake')\n")
    (tmp_path / "pyarrow.py").write_text("open('SHADOWED', 'w').write('pyarrow.py ran')\n")
    (tmp_path / "my_still.py").write_text("class Still:\n    def plan(self, view):\n"
                                          "        return [8] * len(view.searching)\n")
    p = _sh("sweep", "paper", "--methods", "my_still:Still", "--seeds", "0:1", "--steps", "1", "--out", "o",
            "--workers", "1", *FAST, cwd=tmp_path)
    assert not (tmp_path / "SHADOWED").exists(), (tmp_path / "SHADOWED").read_text()
    assert p.returncode == 0, p.stderr
    assert us.load_results(tmp_path / "o")["planner"].tolist() == ["my_still:Still"]


def test_a_planner_package_in_the_current_folder_still_loads(tmp_path, monkeypatch, capsys):
    pkg = tmp_path / "my_pkg_planner"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "rules.py").write_text("STAY = 8\n")
    (pkg / "plan.py").write_text("from .rules import STAY\nclass Still:\n    name = 'still-pkg'\n"
                                 "    def plan(self, view):\n        return [STAY] * len(view.searching)\n")
    monkeypatch.chdir(tmp_path)
    assert main(["run", "paper", "--method", "my_pkg_planner.plan:Still", "--steps", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["method"] == "still-pkg"


@pytest.mark.parametrize("name", ["../../x", "/tmp/uavsearch-abs/y", "a/b/c", "..", ".hidden", "-rf", "<!--<script>",
                                  "C:\\\\evil", "😀"])
def test_default_names_stay_inside_the_folder_given(tmp_path, monkeypatch, capsys, name):
    work = tmp_path / "w"
    out = work / "out"
    out.mkdir(parents=True)
    (work / "s.toml").write_text(f"name = {json.dumps(name, ensure_ascii=False)}\n")
    monkeypatch.chdir(work)
    before = set(tmp_path.rglob("*"))
    assert main(["run", "s.toml", "--steps", "1", *FAST, "--plot", "out/", "--record", "out/", "--html", "out/"]) == 0
    capsys.readouterr()
    made = set(tmp_path.rglob("*")) - before
    assert made and all(out in p.parents for p in made), sorted(map(str, made))
    assert len(list(out.iterdir())) == 3 and all(not p.name.startswith((".", "-")) for p in out.iterdir())


def test_safe_names():
    from uavsearch.files import safe_name

    for text in ("../../x", "/etc/passwd", "..", "a/../b", "x\x00y", "\n", "a b"):
        n = safe_name(text)
        assert n and "/" not in n and "\\" not in n and not n.startswith((".", "-")) and n not in ("..", ".")
        assert all(c.isalnum() or c in "._-+" for c in n)


def _script_block(page: str) -> str:
    start = page.index('<script id="replay-data" type="application/json">') + len(
        '<script id="replay-data" type="application/json">')
    return page[start:page.index("</script>", start)]


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    d = tmp_path_factory.mktemp("rec")
    return Record.load(us.run_mission(us.Scenario.paper(), "greedy", 0, steps=2, record_to=d / "r.npz").record_path)


@pytest.mark.parametrize("payload", PAYLOADS)
def test_no_payload_breaks_out_of_the_viewer_s_script_block(record, payload):
    meta = dict(record.meta, scenario_name=payload, method=payload, options={"name": payload},
                scenario_toml=record.meta["scenario_toml"].replace('name = "paper"', f"name = {json.dumps(payload, ensure_ascii=False)}"),
                created=payload)
    page = render_html(Record(meta, record.arrays))
    block = _script_block(page)
    # Inside the block nothing the HTML parser acts on: no comment, no script, no end tag, no <.
    assert "<" not in block and ">" not in block and "&" not in block
    data = json.loads(block)  # the JSON itself is the same value
    run = data["runs"][0]["meta"]
    assert run["scenario_name"] == payload and run["method"] == payload and run["options"] == {"name": payload}
    assert data["title"].startswith(payload)
    title = re.search(r"<title>(.*?)</title>", page, re.S).group(1)
    assert html.unescape(title) == data["title"] and "<" not in title
    # The page has exactly its own scripts.
    assert page.lower().count("<script") == 2 and page.lower().count("</script") == 2


def test_the_viewer_with_payloads_draws_in_a_browser(record, tmp_path):
    from uavsearch.replay.browser import find_browser

    if find_browser() is None:
        pytest.skip("chromium and chromium-driver are not installed (make test installs them with apt)")
    pytest.importorskip("selenium")
    from uavsearch.replay.browser import headless_chrome, open_viewer

    name = "<!--<script></script><!--"
    meta = dict(record.meta, scenario_name=name, method="</script><script>window.pwned=1</script>")
    path = tmp_path / "v.html"
    path.write_text(render_html(Record(meta, record.arrays)))
    d = headless_chrome()
    try:
        open_viewer(d, path, timeout=15)
        assert d.execute_script("return window.pwned === undefined")
        assert d.find_element("id", "title").text.startswith("</script><script>window.pwned=1</script> on " + name)
    finally:
        d.quit()


def test_toml_from_a_file_name_adds_no_key(tmp_path, monkeypatch, capsys):
    pytest.importorskip("pyproj")
    bad = "a\nsteps = 7\n#\r[x]\n.geojson"
    (tmp_path / bad).write_text(json.dumps({"type": "Feature", "properties": {"role": "boundary"}, "geometry": {
        "type": "Polygon", "coordinates": [[[10, 50], [10.03, 50], [10.03, 50.02], [10, 50.02], [10, 50]]]}}))
    monkeypatch.chdir(tmp_path)
    assert main(["scenario", "from-geojson", bad, "--out", "x.toml"]) == 0
    capsys.readouterr()
    data = tomllib.loads((tmp_path / "x.toml").read_text())
    assert set(data) == {"area", "no_fly"} and "steps" not in data and "x" not in data
    assert (tmp_path / "x.toml").read_text().count("\n# ") == 1  # two comment lines, each one line


@given(st.text(min_size=1, max_size=40))
def test_any_name_writes_toml_that_reads_back_the_same(name):
    s = us.Scenario.paper().replace(name=name)
    text = s.to_toml()
    back = tomllib.loads(text)
    assert back["name"] == name and set(back) == set(json.loads(s.to_json()))
    assert us.Scenario.from_dict(back) == s
