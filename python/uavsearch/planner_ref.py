"""How a Python planner is named: ``package.module:Class`` or
``path/to/file.py:Class``, the constructor arguments it is given
(``--planner-arg key=value``, ``planner_args=``) and the method label its runs
carry everywhere (records, sweeps, comparisons, tables).

The label is the planner's ``name`` (its class name when it has none),
followed, when it is given arguments, by them in parentheses, sorted by key:
``ppo(checkpoint=runs/a.zip,steps=3)``. A value is written as ``--planner-arg``
reads it back (JSON when it parses as JSON, else the text), and text that
could be read otherwise (it parses as JSON, or holds a comma, a parenthesis,
an equals sign, a quote or a space) is written as a JSON string, so two sets
of arguments never share a label. Nothing here imports or runs a planner.
"""

from __future__ import annotations

import hashlib
import json
import keyword
import re
from pathlib import Path
from typing import Any

from ._core import PlannerError

#: What a method given as text must look like to name a Python planner.
FORMS = "package.module:Class or path/to/file.py:Class"


def is_planner(method: str) -> bool:
    """Whether ``method`` names a Python planner (not a built-in method)."""
    return ":" in method


def split(method: str) -> tuple[str, str]:
    """(module or file, attribute) of a planner's method text; PlannerError if
    it is not one of :data:`FORMS`."""
    where, _, attr = method.rpartition(":")
    if not where or not attr or not attr.isidentifier():
        raise PlannerError(f"method {method!r}: a Python planner is given as {FORMS}")
    return where, attr


def is_file(method: str) -> bool:
    """Whether a planner's method text names a file (``path/to/file.py:Class``)
    rather than a module: its first part ends in ``.py`` or holds a slash."""
    where = method.rpartition(":")[0]
    return where.endswith(".py") or "/" in where or "\\" in where


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def parse_args(items: list[str], option: str = "--planner-arg") -> dict[str, Any]:
    """``key=value`` items as constructor arguments: each value read as JSON
    when it parses, else kept as text; keys are Python identifiers, each given once."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep:
            raise ValueError(f"{option} {item!r}: expected KEY=VALUE, e.g. checkpoint=runs/ppo.zip")
        if key in out:
            raise ValueError(f"{option} {key}: given twice")
        out[key] = _value(value)
    return check_args(out, option)


def check_args(args: dict[str, Any] | None, where: str = "planner_args") -> dict[str, Any]:
    """Constructor arguments checked: a dict of identifier keys (not ``scenario``,
    which the planner is given by the run) to JSON values; a plain copy of it."""
    if args is None:
        return {}
    if not isinstance(args, dict):
        raise ValueError(f"{where}: expected a dict of constructor arguments, not a {type(args).__name__}")
    for key, value in args.items():
        if not isinstance(key, str) or not key.isidentifier() or keyword.iskeyword(key):
            raise ValueError(f"{where} {key!r}: a key must be a Python identifier (a constructor argument's name)")
        if key == "scenario":
            raise ValueError(f"{where} scenario: the planner is given the run's scenario itself")
        try:
            json.dumps(value, allow_nan=False)
        except (TypeError, ValueError):
            raise ValueError(f"{where} {key}: {value!r} is not a JSON value (text, a number, true/false, null, "
                             "a list or an object)") from None
    return json.loads(json.dumps(args))


def args_json(args: dict[str, Any] | None) -> str:
    """The arguments as canonical JSON (keys sorted, no spaces): part of a run's identity."""
    return json.dumps(args or {}, sort_keys=True, separators=(",", ":"))


_SPECIAL = set(",()=\"' \t\n[]{}")


def _shown(value: Any) -> str:
    if isinstance(value, str) and value and not (_SPECIAL & set(value)) and _value(value) == value:
        return value
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def label(name: str, args: dict[str, Any] | None) -> str:
    """The method label of a planner called ``name`` given ``args`` (see the module's doc)."""
    if not args:
        return name
    return f"{name}(" + ",".join(f"{k}={_shown(v)}" for k, v in sorted(args.items())) + ")"


def file_module_name(path) -> str:
    """The module name a planner's file is imported under: its stem (letters,
    digits and underscores) and 8 hex digits of its resolved path's SHA-256."""
    p = Path(path)
    return re.sub(r"\W", "_", p.stem) + "_" + hashlib.sha256(str(p).encode()).hexdigest()[:8]
