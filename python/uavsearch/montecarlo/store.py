"""The result store: an embedded SQLite database, one row per finished run,
committed at once, so that an interrupted sweep (even a kill) loses nothing
and a re-run skips what is done.

Damage is expected and handled:
- a file that is not a readable run store (truncated, garbage, another
  program's database, a directory) is a StoreError naming the file and the way
  out (``--rebuild`` moves it aside, keeps it, and salvages every readable row);
- a row whose result cannot be read (bad text, bad JSON, missing fields) is
  skipped, moved to the table ``damaged_runs``, recomputed and reported;
- a store in a read-only directory is opened read-only: complete, it reports;
- two writers share a sweep through claims (table ``claims``): a run is
  computed by the writer that claimed it; a dead writer's claims are taken over.

Provenance: each row keeps its code version (``code_version``) and its
identity without it (``run_id``). The key includes the code version, so a run
stored by another version is never reused; it is kept, and :meth:`Store.stale`
counts it for the report. A store made before runs were keyed by the code
version gets the two columns on opening (its rows: ``run_id`` = their old key,
version unknown). The ``spec`` column is one JSON object (the scenario an
object inside it; older rows hold it as a JSON string, and both are read).
"""

from __future__ import annotations

import json
import math
import os
import socket
import sqlite3
import time
import uuid
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any, Iterable

from ..errors import StoreError, StoreWriteError
from .spec import RunSpec

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    scenario TEXT NOT NULL,
    method TEXT NOT NULL,
    seed INTEGER NOT NULL,
    steps INTEGER,
    spec TEXT NOT NULL,
    result TEXT NOT NULL,
    wall_s REAL,
    finished_at REAL,
    run_id TEXT,
    code_version TEXT,
    scenario_hash TEXT
);
CREATE TABLE IF NOT EXISTS claims (key TEXT PRIMARY KEY, owner TEXT NOT NULL, host TEXT, pid INTEGER, at REAL,
                                   started TEXT);
CREATE TABLE IF NOT EXISTS damaged_runs (key TEXT, raw BLOB, reason TEXT, at REAL);
CREATE TABLE IF NOT EXISTS sweep_runs (key TEXT NOT NULL, label TEXT NOT NULL, at REAL NOT NULL, pos INTEGER NOT NULL,
                                       PRIMARY KEY (key, label)) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS sweeps (at REAL NOT NULL, definition TEXT NOT NULL);
"""
RUN_COLUMNS = {"key", "scenario", "method", "seed", "steps", "spec", "result", "wall_s", "finished_at"}
#: Added with provenance; a store without them gets them when opened writable.
PROVENANCE_COLUMNS = {"run_id": "TEXT", "code_version": "TEXT", "scenario_hash": "TEXT"}
ALL_COLUMNS = ("key", "scenario", "method", "seed", "steps", "spec", "result", "wall_s", "finished_at", "run_id",
               "code_version", "scenario_hash")
#: The fields every stored result has, with their types.
RESULT_FIELDS = {"found_per_step": list, "found_step": list, "false_locks": int, "steps_run": int,
                 "planning_ms": list, "evaluations": list}
#: A claim by another host is taken over after this long without its row.
STALE_CLAIM_S = 6 * 3600.0


def _way_out(path: Path) -> str:
    return f"run again with --rebuild (it keeps the file as {path.name}.damaged-TIME and salvages its readable runs), " \
           f"or move {path.name} aside"


def check_result(raw: Any, spec: RunSpec | None = None) -> tuple[dict | None, str]:
    """A stored result parsed and checked: (result, "") or (None, why not).

    Without ``spec``, its form (the fields and their types). With the run's
    ``spec``, its values too: every count within the run's step limit and
    targets, found counts that never decrease and agree with the steps the
    targets were found at, one planning time and one evaluation count per
    step run, a mission that ended before its limit only with every target
    found. A row that fails is never used (it is set aside and recomputed)."""
    try:
        text = raw.decode("utf-8") if isinstance(raw, (bytes, bytearray)) else str(raw)
        r = json.loads(text, parse_constant=_no_constant)
    except (UnicodeDecodeError, ValueError) as e:
        return None, f"unreadable ({type(e).__name__})"
    if not isinstance(r, dict):
        return None, f"not a result object ({type(r).__name__})"
    for k, t in RESULT_FIELDS.items():
        if not isinstance(r.get(k), t) or isinstance(r.get(k), bool):
            return None, f"field {k} missing or not a {t.__name__}"
    if not r["found_per_step"] or not all(_is_int(v) for v in r["found_per_step"]):
        return None, "found_per_step is not a list of counts"
    if spec is None:
        return r, ""
    why = _check_values(r, spec)
    return (None, why) if why else (r, "")


def check_row(key: str, spec_raw: Any, version: Any, raw: Any) -> tuple[dict | None, str]:
    """A stored row checked whole: its ``spec`` must be the run its key names
    (the key is a hash of the spec and the code version, so an edited spec or a
    row under another key is caught), and its result a run of that spec."""
    r, why = check_result(raw)
    if r is None:
        return r, why
    try:
        text = spec_raw.decode("utf-8") if isinstance(spec_raw, (bytes, bytearray)) else str(spec_raw)
        v = version.decode("utf-8") if isinstance(version, (bytes, bytearray)) else version
        spec = RunSpec.from_stored(json.loads(text, parse_constant=_no_constant), v)
        json.loads(spec.scenario_json)["targets"]
    except (UnicodeDecodeError, ValueError, KeyError, TypeError, AttributeError) as e:
        return None, f"its spec is unreadable ({type(e).__name__})"
    if spec.key != key:
        return None, "its spec is not the run its key names"
    return check_result(raw, spec)


def _no_constant(name: str):
    raise ValueError(f"{name} is not a JSON number")


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v: Any) -> bool:
    """A finite number (an integer of any size is one: math.isfinite would overflow on it)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    return abs(v) < 2**63 if isinstance(v, int) else math.isfinite(v)


def _check_values(r: dict, spec: RunSpec) -> str:
    """Why a result cannot be a run of ``spec`` ("" when it can)."""
    sc = json.loads(spec.scenario_json)
    limit = int(spec.steps if spec.steps is not None else sc["steps"])
    n_t, n_u = len(sc["targets"]), len(sc["uavs"])
    a = sc["area"]
    cells = round(a["width"] / a["l_u"]) * round(a["height"] / a["l_u"])
    fps, fs, run = r["found_per_step"], r["found_step"], r["steps_run"]
    if not 0 <= run <= limit:
        return f"steps_run = {run} is outside [0, {limit}] (the step limit)"
    if len(fps) != limit + 1:
        return f"found_per_step has {len(fps)} entries, not step limit + 1 = {limit + 1}"
    if len(fs) != n_t or not all(f is None or (_is_int(f) and 1 <= f <= run) for f in fs):
        return f"found_step must be {n_t} steps in [1, steps_run = {run}] or null"
    if any(not 0 <= v <= n_t for v in fps):
        return f"found_per_step has a count outside [0, {n_t}] (the targets)"
    if any(b < a for a, b in zip(fps, fps[1:])):
        return "found_per_step decreases"
    if any(fps[k] != sum(f is not None and f <= k for f in fs) for k in range(limit + 1)):
        return "found_per_step disagrees with found_step"
    if run < limit and fps[run] != n_t:
        return f"the mission ended at step {run} < {limit} without finding every target"
    if not _is_int(r["false_locks"]) or not 0 <= r["false_locks"] <= run * n_u:
        return f"false_locks is not a count in [0, steps_run x UAVs = {run * n_u}] (one lock a UAV a step at most)"
    for k in ("planning_ms", "evaluations"):
        if len(r[k]) != run:
            return f"{k} has {len(r[k])} entries, not steps_run = {run}"
    if not all(_is_num(v) and v >= 0 for v in r["planning_ms"]):
        return "planning_ms has a value that is not a finite time >= 0"
    if not all(_is_int(v) and v >= 0 for v in r["evaluations"]):
        return "evaluations has a value that is not a count"
    # Every run of this code version has these (its key has the code version that writes them).
    cov = r.get("covered_per_step")
    if not isinstance(cov, list) or len(cov) != run + 1 or not all(_is_num(v) and 0 <= v <= 1 for v in cov):
        return "covered_per_step is not steps_run + 1 shares in [0, 1]"
    cells_at_end = r.get("final_uav_cells")
    if not isinstance(cells_at_end, list) or len(cells_at_end) != n_u \
            or not all(_is_int(c) and 0 <= c < cells for c in cells_at_end) or len(set(cells_at_end)) != n_u:
        return f"final_uav_cells is not {n_u} distinct mission cells (at most one UAV holds a cell)"
    wall = r.get("wall_s")
    if wall is not None and not (_is_num(wall) and wall >= 0):
        return "wall_s is not a finite time >= 0"
    return ""


def process_start(pid: int) -> str | None:
    """When process ``pid`` started (clock ticks since boot, with the boot's id):
    a PID that the system has reused for another process has another start.
    None where /proc does not tell."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            ticks = f.read().rsplit(")", 1)[1].split()[19]
        with open("/proc/sys/kernel/random/boot_id") as f:
            boot = f.read().strip()
    except (OSError, IndexError):
        return None
    return f"{boot}:{ticks}"


def _alive(pid: int, started: str | None = None) -> bool:
    """Whether the process that made a claim runs: its PID is alive, not a
    zombie, and (when the claim recorded it) started when the claim says."""
    if started and process_start(pid) not in (None, started):
        return False  # the PID now belongs to another process
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True


def _sql_int(v: int) -> int | str:
    """An integer as SQLite stores it: seeds from 2^63 up (a 64-bit seed) as text."""
    return v if -(2**63) <= v < 2**63 else str(v)


def _as_run(spec: RunSpec) -> dict[str, Any]:
    """How a sweep labelled a run (``sweep_runs.label``): its setting and its method."""
    return {"label": spec.label, "method_label": spec.method_label, "fingerprint": spec.fingerprint}


def _dir_writable(d: Path) -> bool:
    try:
        fd = os.open(d / f".uavsearch-write-test-{os.getpid()}", os.O_CREAT | os.O_WRONLY | os.O_EXCL, 0o600)
    except OSError:
        return False
    os.close(fd)
    try:
        os.unlink(d / f".uavsearch-write-test-{os.getpid()}")
    except OSError:
        pass
    return True


class Store:
    """A run store at ``path``. ``rebuild`` moves a damaged file aside first
    (salvaging its readable rows); a store whose folder cannot be written is
    opened read-only (``readonly`` is then True)."""

    def __init__(self, path: str | Path, *, rebuild: bool = False):
        self.path = Path(path)
        self.damaged: list[tuple[str, str]] = []
        self.salvaged = 0
        self.owner = f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"
        self._started = process_start(os.getpid())
        self._db: sqlite3.Connection | None = None
        self._provenance = False
        self._sweep_at: float | None = None  # the sweep whose runs are recorded (begin_sweep), and their order
        self._sweep_pos: dict[str, int] = {}
        parent = self.path.parent
        if parent.exists() and not parent.is_dir():
            raise StoreError(f"{parent} is a file, not a folder: the run store {self.path} cannot live there")
        if not parent.exists():
            try:
                parent.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise StoreError(f"cannot create the folder {parent} for the run store: {e.strerror or e}") from None
        self.readonly = not _dir_writable(parent)
        if rebuild and (self.path.exists() or self.path.is_symlink()):
            if self.readonly:
                raise StoreError(f"{parent} is read-only: --rebuild cannot move {self.path.name} aside there")
            self._rebuild()
        if self.path.is_dir():
            raise StoreError(f"{self.path} is a directory, not a run store: {_way_out(self.path)}")
        if self.readonly and not self.path.exists():
            raise StoreError(f"{parent} is read-only and holds no run store ({self.path.name}): give a writable --out")
        try:
            self._db = self._connect()
            self._check()
        except sqlite3.OperationalError as e:
            self.close()
            if any(w in str(e) for w in ("disk I/O error", "disk is full", "database is locked", "unable to open")):
                raise StoreWriteError(f"{self.path}: cannot open the run store ({e}): free some space, check the "
                                      "folder's permissions, or wait for the other writer, then run again") from None
            raise StoreError(f"{self.path} is damaged or not a run store ({e}): {_way_out(self.path)}") from None
        except sqlite3.DatabaseError as e:
            self.close()
            raise StoreError(f"{self.path} is damaged or not a run store ({e}): {_way_out(self.path)}") from None

    # --- opening ---------------------------------------------------------------------------
    def _connect(self) -> sqlite3.Connection:
        if self.readonly:
            try:
                db = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True, timeout=60, isolation_level=None)
                db.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()
            except sqlite3.OperationalError:
                # A WAL store in a read-only folder: nobody can be writing it, so read it as immutable.
                db = sqlite3.connect(f"file:{self.path}?immutable=1", uri=True, timeout=60, isolation_level=None)
        else:
            db = sqlite3.connect(self.path, timeout=60, isolation_level=None)
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=NORMAL")
        db.text_factory = bytes
        return db

    def _check(self) -> None:
        db = self._db
        ok = db.execute("PRAGMA quick_check").fetchone()[0]
        ok = ok.decode() if isinstance(ok, bytes) else ok
        if ok != "ok":
            raise sqlite3.DatabaseError(f"integrity check: {ok}")
        tables = {(r[0].decode() if isinstance(r[0], bytes) else r[0])
                  for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if "runs" not in tables:
            if tables - {"claims", "damaged_runs", "sqlite_sequence"}:
                raise sqlite3.DatabaseError(f"an SQLite database of something else (tables: {', '.join(sorted(tables))})")
            if self.readonly:
                raise sqlite3.DatabaseError("no runs table, and the folder is read-only")
        else:
            cols = {(r[1].decode() if isinstance(r[1], bytes) else r[1]) for r in db.execute("PRAGMA table_info(runs)")}
            if not RUN_COLUMNS <= cols:
                raise sqlite3.DatabaseError(f"its runs table has other columns ({', '.join(sorted(cols))})")
            if not self.readonly:
                for name, kind in PROVENANCE_COLUMNS.items():
                    if name not in cols:
                        db.execute(f"ALTER TABLE runs ADD COLUMN {name} {kind}")
                # Rows stored before the key had a code version: their key is their run_id.
                db.execute("UPDATE runs SET run_id = key WHERE run_id IS NULL")
                cols |= set(PROVENANCE_COLUMNS)
            self._provenance = set(PROVENANCE_COLUMNS) <= cols
        if not self.readonly:
            db.executescript(SCHEMA)
            claim_cols = {(r[1].decode() if isinstance(r[1], bytes) else r[1]) for r in db.execute("PRAGMA table_info(claims)")}
            if "started" not in claim_cols:  # a store made before claims kept their process's start
                db.execute("ALTER TABLE claims ADD COLUMN started TEXT")
            db.execute("CREATE INDEX IF NOT EXISTS runs_run_id ON runs (run_id)")
            self._provenance = True

    def _rebuild(self) -> None:
        """Move the store aside (never delete it) and copy its readable, valid rows into a new one."""
        aside = self.path.with_name(f"{self.path.name}.damaged-{time.strftime('%Y%m%d-%H%M%S')}")
        os.replace(self.path, aside)
        for extra in ("-wal", "-shm"):
            side = self.path.with_name(self.path.name + extra)
            if side.exists():
                os.replace(side, aside.with_name(aside.name + extra))
        rows = []
        if aside.is_file():
            try:
                old = sqlite3.connect(f"file:{aside}?mode=ro", uri=True)
                old.text_factory = bytes
                (top,) = old.execute("SELECT COALESCE(MAX(rowid), 0) FROM runs").fetchone()
                have = {(r[1].decode() if isinstance(r[1], bytes) else r[1]) for r in old.execute("PRAGMA table_info(runs)")}
                cols = [c for c in ALL_COLUMNS if c in have]
                for lo in range(0, int(top) + 1, 64):
                    try:
                        rows += old.execute(f"SELECT {', '.join(cols)} "
                                            "FROM runs WHERE rowid BETWEEN ? AND ?", (lo, lo + 63)).fetchall()
                    except sqlite3.DatabaseError:
                        continue
                old.close()
            except sqlite3.DatabaseError:
                pass
        db = sqlite3.connect(self.path, isolation_level=None)
        db.executescript(SCHEMA)
        for row in rows:
            key = row[cols.index("key")]
            key = key.decode("utf-8", "replace") if isinstance(key, bytes) else str(key)
            spec = row[cols.index("spec")] if "spec" in cols else None
            version = row[cols.index("code_version")] if "code_version" in cols else None
            if check_row(key, spec, version, row[cols.index("result")])[0] is None:
                continue
            dec = [v.decode("utf-8", "replace") if isinstance(v, bytes) else v for v in row]
            db.execute(f"INSERT OR IGNORE INTO runs ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})", dec)
            self.salvaged += 1
        db.execute("UPDATE runs SET run_id = key WHERE run_id IS NULL")
        db.close()

    # --- context ---------------------------------------------------------------------------
    def close(self) -> None:
        if self._db is not None:
            if not self.readonly:
                try:
                    self._db.execute("DELETE FROM claims WHERE owner = ?", (self.owner,))
                except sqlite3.DatabaseError:
                    pass
            self._db.close()
            self._db = None

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- reading ---------------------------------------------------------------------------
    def results(self, keys: Iterable[str]) -> dict[str, dict]:
        """The valid stored results of these keys. Bad rows are skipped, noted in
        ``damaged`` and (when writable) moved to ``damaged_runs`` to be recomputed."""
        keys = list(keys)
        out: dict[str, dict] = {}
        for i in range(0, len(keys), 500):
            chunk = keys[i:i + 500]
            version = "code_version" if self._provenance else "NULL"
            q = f"SELECT key, spec, {version}, result FROM runs WHERE key IN ({','.join('?' * len(chunk))})"
            for k, spec, v, raw in self._db.execute(q, chunk):
                key = k.decode("utf-8", "replace") if isinstance(k, bytes) else str(k)
                r, why = check_row(key, spec, v, raw)
                if r is None:
                    self._set_aside(key, raw, why)
                else:
                    out[key] = r
        return out

    def _set_aside(self, key: str, raw: Any, why: str) -> None:
        self.damaged.append((key, why))
        if self.readonly:
            return
        with self._tx():
            self._db.execute("INSERT INTO damaged_runs VALUES (?, ?, ?, ?)",
                             (key, raw if isinstance(raw, bytes) else str(raw).encode(), why, time.time()))
            self._db.execute("DELETE FROM runs WHERE key = ?", (key,))

    def done_keys(self, keys: Iterable[str]) -> set[str]:
        return set(self.results(keys))

    def get(self, spec: RunSpec) -> dict[str, Any] | None:
        return self.results([spec.key]).get(spec.key)

    def count(self) -> int:
        return self._db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]

    def rows(self) -> list[tuple]:
        rows = self._db.execute("SELECT key, scenario, method, seed, steps, result FROM runs ORDER BY key").fetchall()
        return [tuple(v.decode("utf-8", "replace") if isinstance(v, bytes) else v for v in r) for r in rows]

    def stale(self, specs: Iterable[RunSpec]) -> dict[str, int]:
        """Stored runs of these specs from another code version (kept, never
        reused): {code version: count}, "unknown" for rows stored before runs
        carried one."""
        specs = list(specs)
        keys = {s.key for s in specs}
        ids = sorted({s.run_id for s in specs})
        out: dict[str, int] = {}
        col = "run_id" if self._provenance else "key"
        version = "code_version" if self._provenance else "NULL"
        for i in range(0, len(ids), 500):
            chunk = ids[i:i + 500]
            q = f"SELECT key, {version} FROM runs WHERE {col} IN ({','.join('?' * len(chunk))})"
            for k, v in self._db.execute(q, chunk):
                k = k.decode() if isinstance(k, bytes) else k
                if k in keys:
                    continue
                v = v.decode() if isinstance(v, bytes) else v
                out[v or "unknown"] = out.get(v or "unknown", 0) + 1
        return out

    def stored_spec(self, key: str) -> RunSpec | None:
        """The spec of a stored run, read back from its ``spec`` column."""
        row = self._db.execute("SELECT spec, " + ("code_version" if self._provenance else "NULL")
                               + " FROM runs WHERE key = ?", (key,)).fetchone()
        if row is None:
            return None
        raw, version = [v.decode() if isinstance(v, bytes) else v for v in row]
        return RunSpec.from_stored(json.loads(raw), version)

    # --- writing ---------------------------------------------------------------------------
    @contextmanager
    def _tx(self):
        """One write transaction. A write that SQLite cannot make (a full disk,
        an I/O error, a lock held too long) is a StoreWriteError (exit 1): the
        runs committed before it are kept."""
        try:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield
            except BaseException:
                try:
                    self._db.execute("ROLLBACK")
                except sqlite3.Error:
                    pass
                raise
            self._db.execute("COMMIT")
        except sqlite3.OperationalError as e:
            raise StoreWriteError(f"{self.path}: cannot write the run store ({e}); the runs stored so far are "
                                  "kept: free some space (or wait for the other writer) and run again to resume") from None

    def put(self, spec: RunSpec, result: dict[str, Any]) -> None:
        """Store one finished run (idempotent: a key is stored once) and drop its claim."""
        with self._tx():
            self._db.execute(
                f"INSERT OR IGNORE INTO runs ({', '.join(ALL_COLUMNS)}) VALUES ({', '.join('?' * len(ALL_COLUMNS))})",
                (spec.key, spec.scenario_name, spec.method, _sql_int(spec.seed), spec.steps, json.dumps(spec.to_stored()),
                 json.dumps(result), result.get("wall_s"), time.time(), spec.run_id, spec.code_version,
                 spec.scenario_hash),
            )
            self._db.execute("DELETE FROM claims WHERE key = ?", (spec.key,))
            if self._sweep_at is not None:
                self._note_runs([spec])

    def claim(self, key: str) -> bool:
        """Claim a run that is not stored: True if this store's owner may compute it.
        A claim by a dead process on this host (or a stale one) is taken over."""
        host = socket.gethostname()
        with self._tx():
            if self._db.execute("SELECT 1 FROM runs WHERE key = ?", (key,)).fetchone():
                return False
            row = self._db.execute("SELECT owner, host, pid, at, started FROM claims WHERE key = ?", (key,)).fetchone()
            if row is not None:
                owner, c_host, pid, at, started = [v.decode() if isinstance(v, bytes) else v for v in row]
                if owner == self.owner:
                    return True
                dead = (c_host == host and not _alive(int(pid), started)) or time.time() - float(at) > STALE_CLAIM_S
                if not dead:
                    return False
            self._db.execute("INSERT OR REPLACE INTO claims (key, owner, host, pid, at, started) VALUES (?, ?, ?, ?, ?, ?)",
                             (key, self.owner, host, os.getpid(), time.time(), self._started))
            return True

    # --- the sweeps run on this store --------------------------------------------------------------
    def begin_sweep(self, definition: dict[str, Any], keys: Iterable[str] = ()) -> None:
        """Record a sweep (its ``definition``, without the scenarios' values)
        as run on this store: from now on, every run it stores (:meth:`put`)
        or finds stored (:meth:`register`) is recorded as its run, with its
        label (its scenario source and overrides), so that the folder's table
        is made from every sweep ever run on it (:meth:`registered`). A store
        older than this record gets its sweeps' runs (their labels say so)
        recorded first. ``keys``: the sweep's runs in its order (the table's)."""
        if self.readonly:
            return
        self._sweep_at = time.time()
        self._sweep_pos = {k: i for i, k in enumerate(keys)}
        brief = {k: v for k, v in definition.items() if k != "scenarios"}
        brief["scenarios"] = [{k: v for k, v in sc.items() if k != "values"} for sc in definition.get("scenarios", [])]
        with self._tx():
            if self._db.execute("SELECT COUNT(*) FROM sweeps").fetchone()[0] == 0:
                self._adopt()
            self._db.execute("INSERT INTO sweeps VALUES (?, ?)", (self._sweep_at, json.dumps(brief)))

    def register(self, specs: Iterable[RunSpec]) -> None:
        """Record stored runs as runs of the sweep begun (:meth:`begin_sweep`; none: nothing)."""
        specs = list(specs)
        if self._sweep_at is None or self.readonly or not specs:
            return
        with self._tx():
            self._note_runs(specs)

    def _note_runs(self, specs: Iterable[RunSpec]) -> None:
        self._db.executemany("INSERT OR REPLACE INTO sweep_runs VALUES (?, ?, ?, ?)",
                             [(s.key, json.dumps(_as_run(s), sort_keys=True), self._sweep_at,
                               self._sweep_pos.get(s.key, len(self._sweep_pos))) for s in specs])

    def _adopt(self) -> None:
        """The runs a sweep stored before sweeps were recorded: labelled with a source and overrides only."""
        for pos, (key, spec) in enumerate(self._db.execute("SELECT key, spec FROM runs ORDER BY rowid").fetchall()):
            try:
                label = json.loads(spec).get("label") or {}
            except (ValueError, AttributeError):
                continue
            if isinstance(label, dict) and set(label) == {"source", "overrides"}:
                k = key.decode() if isinstance(key, bytes) else key
                self._db.execute("INSERT OR IGNORE INTO sweep_runs VALUES (?, ?, 0, ?)",
                                 (k, json.dumps(label, sort_keys=True), pos))

    def registered(self) -> tuple[list[tuple[RunSpec, dict[str, Any]]], list[dict[str, Any]]]:
        """Every run of every sweep recorded on this store, stored and valid,
        each as the sweep that ran it last labelled it (its setting's label and
        its method label: a run stored before labels came from the planner
        gets the planner's label of today's sweep that found it; oldest first), and
        the sweeps' definitions (oldest first)."""
        version = "code_version" if self._provenance else "NULL"
        try:
            rows = self._db.execute(
                f"SELECT r.key, r.spec, r.{version}, r.result, s.label FROM sweep_runs s JOIN runs r ON r.key = s.key "
                "ORDER BY s.at, s.pos").fetchall()
            sweeps = self._db.execute("SELECT definition FROM sweeps ORDER BY at").fetchall()
        except sqlite3.OperationalError:  # a read-only store made before sweeps were recorded
            return [], []
        out: dict[str, tuple[RunSpec, dict[str, Any]]] = {}
        for k, spec_raw, v, raw, label in rows:
            key = k.decode("utf-8", "replace") if isinstance(k, bytes) else str(k)
            r, _ = check_row(key, spec_raw, v, raw)
            if r is None:
                continue
            spec = RunSpec.from_stored(json.loads(spec_raw), v.decode() if isinstance(v, bytes) else v)
            seen = json.loads(label)
            if "label" not in seen:  # a run adopted from before sweeps were recorded: its sweep label only
                seen = {"label": seen}
            out.pop(key, None)  # the latest label last
            out[key] = (replace(spec, label=seen["label"], method_label=seen.get("method_label", spec.method_label),
                                fingerprint=seen.get("fingerprint", spec.fingerprint)), r)
        return list(out.values()), [json.loads(d) for (d,) in sweeps]

    def release(self, key: str) -> None:
        self._db.execute("DELETE FROM claims WHERE key = ? AND owner = ?", (key, self.owner))
