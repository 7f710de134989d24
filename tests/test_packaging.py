"""Issue 11, packaging: the entry points, the types (py.typed, a stub checked by
mypy.stubtest), the licence and citation, the metadata, the CLI's help, exit
codes, piped tables and limits, the Makefile's installs, and a release wheel
that installs into a fresh venv and runs the demo."""

import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import uavsearch as us
from uavsearch import provenance
from uavsearch.cli import main

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build"
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def cli(*args, env=None, **kw):
    e = dict(os.environ, COLUMNS="250", TERMINAL_WIDTH="250", **(env or {}))
    return subprocess.run([sys.executable, "-m", "uavsearch", *args], capture_output=True, text=True, env=e,
                          timeout=300, **kw)


def test_version_and_python_m(capsys):
    assert main(["--version"]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith(f"uavsearch {us.__version__} (code version {provenance.code_version()}")
    p = cli("--version")
    assert p.returncode == 0 and p.stdout.strip() == line
    assert us.__version__ == PYPROJECT["project"]["version"]


@pytest.mark.slow
def test_the_stub_matches_the_compiled_module():
    pytest.importorskip("mypy")
    stub = Path(us.__file__).with_name("_core.pyi")
    assert stub.exists() and Path(us.__file__).with_name("py.typed").exists()
    env = dict(os.environ, MYPY_CACHE_DIR=str(BUILD / "mypy"))
    p = subprocess.run([sys.executable, "-m", "mypy.stubtest", "uavsearch._core", "--mypy-config-file", str(ROOT / "pyproject.toml")],
                       capture_output=True, text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-2000:]
    assert "Success" in p.stdout


def test_licence_citation_and_metadata():
    yaml = pytest.importorskip("yaml")
    assert "MIT License" in (ROOT / "LICENSE").read_text()
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["version"] == us.__version__
    paper = cff["preferred-citation"]
    assert paper["doi"] == "10.20517/ir.2023.30" and [a["family-names"] for a in paper["authors"]] == \
        ["Wang", "Guo", "Zou", "Li"]
    assert cff["repository-code"].startswith("https://")
    meta = PYPROJECT["project"]
    assert meta["license"] == "MIT" and meta["authors"] and meta["urls"]["Paper"].endswith(paper["doi"])
    assert "Typing :: Typed" in meta["classifiers"]


def _words(text: str) -> set[str]:
    return set(re.findall(r"[\w.:-]+", text.replace("│", " ")))


def test_the_command_line_starts_without_the_heavy_libraries():
    """uavsearch.cli imports each command's work inside the command (cli/__init__.py says why):
    the app and its --help need none of these."""
    heavy = ["matplotlib", "pandas", "scipy", "ray", "optuna", "torch", "gymnasium", "pettingzoo", "pyarrow"]
    code = f"import sys, uavsearch.cli; print([m for m in {heavy!r} if m in sys.modules])"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"


def test_help_lists_the_choices():
    from uavsearch.experiments.registry import EXPERIMENTS, GROUPS

    run = _words(cli("run", "--help").stdout)
    assert all(m in run or f"{m}," in run or f"{m}." in run for m in us.methods()), run
    rep = cli("reproduce", "--help").stdout
    words = {w.rstrip(",.;") for w in _words(rep)}
    missing = [n for n in [*EXPERIMENTS, *GROUPS] if n not in words]
    assert not missing, (missing, rep)
    sweep = {w.rstrip(",.") for w in _words(cli("sweep", "--help").stdout)}
    assert set(us.methods()) <= sweep


@pytest.mark.parametrize("argv, code, needle", [
    (["sweep", "paper", "--seeds", "0:2", "--out", "x"], 2, "--methods"),           # a usage error
    (["run", "--method", "nope"], 2, "nope"),                                        # an input error
    (["sweep", "paper", "--methods", "greedy", "--seeds", "0:2", "--out", "{tmp}", "--backend", "ray",
      "--address", "127.0.0.1:9"], 1, "cannot reach"),                               # a runtime failure
])
def test_exit_codes(tmp_path, argv, code, needle):
    p = cli(*[a.replace("{tmp}", str(tmp_path / "o")) for a in argv], cwd=tmp_path)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == code and len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0], p.stderr


def test_the_bench_table_is_whole_when_piped():
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "TERMINAL_WIDTH")}
    p = subprocess.run([sys.executable, "-m", "uavsearch", "bench", "--plan-repeats", "1", "--skip-rollout",
                        "--repeats", "3", "--numpy-repeats", "2", "--skip-env"], capture_output=True, text=True, env=env,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    header = next(ln for ln in lines if "N_U" in ln)
    for col in ("N_U", "N_K", "mode", "planning step", "candidates", "objective calls", "objectives/s",
                "numpy objective", "numpy / this"):
        assert col in header, (col, header)
    rows = [ln for ln in lines if re.match(r"^│ [36]\s+│", ln)]
    assert len(rows) == 4 and len({len(r) for r in rows}) == 1 and len(rows[0]) > 80


LIMITS = [
    ("--steps", "-1", "[0, 1000000]"), ("--steps", "1000001", "[0, 1000000]"),
]
COMMANDS = {
    "run": ["run"],
    "reproduce": ["reproduce", "fig12", "--runs", "1", "--out", "{tmp}"],
    "sweep": ["sweep", "paper", "--methods", "greedy", "--seeds", "0:1", "--out", "{tmp}"],
}


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("option, value, allowed", LIMITS)
def test_one_range_per_option_in_every_command(tmp_path, capsys, command, option, value, allowed):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in COMMANDS[command]] + [option, value]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and allowed in err[0] and option in err[0], err


def test_the_other_shared_ranges_agree(tmp_path, capsys):
    def line(argv):
        assert main(argv) == 2
        return capsys.readouterr().err.strip()

    sw = ["sweep", "paper", "--methods", "greedy", "--out", str(tmp_path)]
    assert "[1, 1024]" in line(["reproduce", "fig12", "--workers", "0", "--out", str(tmp_path)])
    assert "[1, 1024]" in line([*sw, "--seeds", "0:1", "--workers", "0"])
    assert "[1, 10000]" in line(["reproduce", "fig12", "--runs", "10001", "--out", str(tmp_path)])
    assert "[1, 10000]" in line([*sw, "--seeds", "0:10001"])
    top = "[0, 18446744073709551615]"
    assert top in line(["run", "--seed", "-1"]) and top in line([*sw, "--seeds", "-1:2"])


def test_make_demo_installs_only_the_demo_and_does_not_rebuild():
    make = subprocess.run(["make", "-C", str(ROOT), "build"], capture_output=True, text=True, timeout=900)
    assert make.returncode == 0, make.stderr[-2000:]
    assert subprocess.run(["make", "-C", str(ROOT), "-q", "build"]).returncode == 0, "build is up to date"
    dry = subprocess.run(["make", "-C", str(ROOT), "-n", "demo"], capture_output=True, text=True).stdout
    assert "maturin" not in dry and "pip install" not in dry and "uavsearch demo" in dry
    forced = subprocess.run(["make", "-C", str(ROOT), "-n", "-B", "demo"], capture_output=True, text=True).stdout
    assert "maturin develop" in forced and "--extras" not in forced and "test-requirements" not in forced
    base = " ".join(PYPROJECT["project"]["dependencies"])
    assert not re.search(r"\b(ray|pandas|pyarrow|pytest|mypy)\b", base), base


@pytest.mark.slow
@pytest.mark.wheel
def test_a_release_wheel_installs_in_a_fresh_venv_and_runs_the_demo():
    """`maturin build --release`, a new venv with nothing but the wheel and its dependencies, `uavsearch demo`.
    The wheel's code version equals this checkout's: the same source gives the same key."""
    wheels, venv, out = BUILD / "wheel", BUILD / "wheel-venv", BUILD / "wheel-demo"
    for d in (wheels, out):
        subprocess.run(["rm", "-rf", str(d)], check=True)
    env = dict(os.environ, VIRTUAL_ENV=sys.prefix, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}")
    b = subprocess.run([str(Path(sys.executable).with_name("maturin")), "build", "--release", "-q", "-o", str(wheels)],
                       cwd=ROOT, capture_output=True, text=True, env=env, timeout=1800)
    assert b.returncode == 0, b.stderr[-3000:]
    (wheel,) = wheels.glob("uavsearch-*.whl")
    import zipfile

    names = zipfile.ZipFile(wheel).namelist()
    from uavsearch.replay.html import SCRIPTS

    for f in ("uavsearch/py.typed", "uavsearch/_core.pyi", "uavsearch/scenarios/paper.toml",
              "uavsearch/replay/static/viewer.html", *(f"uavsearch/replay/static/{n}" for n in SCRIPTS)):
        assert f in names, f
    assert any(n.endswith("licenses/LICENSE") for n in names)
    base = Path(sys.base_prefix) / "bin" / "python3"
    subprocess.run([str(base), "-m", "venv", "--clear", str(venv)], check=True, timeout=300)
    clean = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "--no-compile", "--disable-pip-version-check",
                          str(wheel)], capture_output=True, text=True, env=clean, timeout=1800)
    assert pip.returncode == 0, pip.stderr[-3000:]
    demo = subprocess.run([str(venv / "bin" / "uavsearch"), "demo", "--out", str(out)], capture_output=True,
                          text=True, env=clean, cwd=BUILD, timeout=600)
    assert demo.returncode == 0, demo.stderr[-3000:]
    for f in ("mission.png", "mission.html", "mission.npz", "fig8.png"):
        assert (out / f).stat().st_size > 10_000, f
    version = subprocess.run([str(venv / "bin" / "uavsearch"), "--version"], capture_output=True, text=True,
                             env=clean, cwd=BUILD).stdout
    assert f"code version {provenance.code_version()}" in version and "git" not in version
    # Only the demo's dependencies came with the wheel: no Ray, no pandas.
    probe = subprocess.run([str(venv / "bin" / "python"), "-c", "import importlib.util as u; "
                            "print([m for m in ('ray', 'pandas', 'pyarrow') if u.find_spec(m)])"],
                           capture_output=True, text=True, env=clean, cwd=BUILD)
    assert probe.stdout.strip() == "[]", probe.stdout
