"""Scenarios: the area, the UAVs, the targets and every model parameter.

The defaults are the paper's (Section 6). They are defined once, in the Rust
core (``crates/uavsearch-core/src/scenario``), and read here through the
binding; the pydantic models below give them names, types and documentation.
The core validates every range when a scenario is built, so a bad value is
refused with a message that names the field and its allowed range.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Optional, Union

import tomlkit
from pydantic import (AfterValidator, AllowInfNan, BaseModel, ConfigDict, Discriminator, Field, Strict, StrictBool, Tag,
                      ValidationError, model_serializer, model_validator)

from . import _core
from ._core import ScenarioError

_DEFAULTS: dict[str, Any] = json.loads(_core.default_scenario_json())
#: The paper's scenario and method (the core's Scenario::paper: lambda_g = 0, N_K = 20).
_PAPER: dict[str, Any] = json.loads(_core.paper_scenario_json())
PRESET_DIR = Path(__file__).parent / "scenarios"
#: The defaults of [comms] (the section itself is absent by default).
_COMMS: dict[str, Any] = json.loads(_core.normalize_scenario('{"comms": {}}'))["comms"]


def _default(section: str, key: str) -> Any:
    return _DEFAULTS[section][key]


#: Numbers as a scenario takes them: an int or a float, finite, never a boolean
#: or a string (TOML's `true` is not 1, `nan` is not a value).
Num = Annotated[float, Strict(), AllowInfNan(False)]


def _int64(v: int) -> int:
    if not -(2**63) <= v < 2**63:
        raise ValueError("beyond 64 bits")
    return v


#: An integer the core can hold (64 bits); its range is the core's (limits.rs).
Int = Annotated[int, Strict(), AfterValidator(_int64)]
Bool = StrictBool


def _where(loc: tuple) -> str:
    """A pydantic location as the dotted field name: targets[0].mean[1]."""
    out = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            out += f"[{part}]"
        elif i > 0 and isinstance(loc[i - 1], int) and part in ("normal", "uniform", "position", "table"):
            continue  # the discriminator's branch, not a field
        else:
            out += ("." if out else "") + str(part)
    return out or "scenario"


def _shown(v: Any) -> str:
    try:
        return json.dumps(v)
    except (TypeError, ValueError):
        return repr(v)


def _scenario_error(e: ValidationError) -> ScenarioError:
    """The first error of a pydantic ValidationError as one ScenarioError line."""
    first = e.errors(include_url=False)[0]
    where, kind, got = _where(tuple(first["loc"])), first["type"], first.get("input")
    if kind == "float_type":
        why = "a number, not a boolean" if isinstance(got, bool) else "a number"
        return ScenarioError(f"{where} = {_shown(got)} is out of range: must be {why}")
    if kind == "finite_number":
        return ScenarioError(f"{where} = {_shown(got)} is out of range: must be a finite number")
    if kind == "int_type":
        why = "an integer, not a boolean" if isinstance(got, bool) else "an integer"
        return ScenarioError(f"{where} = {_shown(got)} is out of range: must be {why}")
    if kind == "bool_type":
        return ScenarioError(f"{where} = {_shown(got)} is out of range: must be true or false")
    if kind == "extra_forbidden":
        return ScenarioError(f"{where}: unknown field (see `uavsearch scenario show` for every field)")
    if kind == "missing":
        return ScenarioError(f"{where}: missing (this field has no default)")
    if kind == "value_error" and isinstance(got, int) and "beyond 64 bits" in first["msg"]:
        ranges = {n: (lo, hi, what) for n, lo, hi, what in _core.int_ranges()}
        lo, hi, what = ranges.get(where, (-(2**63), 2**63 - 1, "a 64-bit integer"))
        text = str(got)
        shown = text if len(text) <= 30 else f"{text[:12]}...{text[-6:]} ({len(text)} digits)"
        return ScenarioError(f"{where} = {shown} is out of range: must be an integer in [{lo}, {hi}] ({what})")
    return ScenarioError(f"{where}: {first['msg']} (got {_shown(got)[:80]})")


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    @classmethod
    def model_validate(cls, obj: Any, **kw: Any):  # type: ignore[override]
        try:
            return super().model_validate(obj, **kw)
        except ValidationError as e:
            raise _scenario_error(e) from None

    @classmethod
    def model_validate_json(cls, data: Any, **kw: Any):  # type: ignore[override]
        try:
            return super().model_validate_json(data, **kw)
        except ValidationError as e:
            raise _scenario_error(e) from None


class GeoRef(_Frozen):
    """Where an area from GeoJSON lies (not in the paper): x east and y north are
    the azimuthal equidistant projection (WGS 84) centred on ``centre``, shifted
    so that (0, 0) is ``origin``; both [longitude, latitude], degrees."""

    centre: tuple[Num, Num]
    origin: tuple[Num, Num]


class _OmitsUnset(_Frozen):
    """A section whose unset optional fields are left out of its dump, as the
    core writes them (TOML has no null), so its JSON and hash stay as they were."""

    #: The fields left out when None; None: every field.
    _omitted: ClassVar[Optional[tuple[str, ...]]] = None

    @model_serializer(mode="wrap")
    def _without_unset(self, handler):
        data = handler(self)
        if not isinstance(data, dict):
            return data
        return {k: v for k, v in data.items() if v is not None or (self._omitted is not None and k not in self._omitted)}


class AreaParams(_OmitsUnset):
    """The mission area and its two grids (Section 2.1, 3.1), metres."""

    _omitted = ("geo",)

    width: Num = _default("area", "width")
    height: Num = _default("area", "height")
    l_u: Num = Field(_default("area", "l_u"), description="L_U, side of a mission cell")
    l_t: Num = Field(_default("area", "l_t"), description="L_T, side of a probability cell")
    boundary: tuple[tuple[Num, Num], ...] = Field(
        tuple(tuple(v) for v in _default("area", "boundary")),
        description="optional boundary polygon, metres; cells whose centre lies outside are masked (not in the paper)")
    geo: Optional[GeoRef] = Field(None, description="optional geographic reference of the metres (areas from GeoJSON); "
                                                    "the mission never reads it, replays show lon/lat with it")



class NoFlyZone(_Frozen):
    """A no-fly zone (not in the paper): cells whose centre lies inside the polygon are masked."""

    polygon: tuple[tuple[Num, Num], ...]


class MotionParams(_Frozen):
    """Target motion and evasion (Eq 1-5)."""

    l_tmax: Num = _default("motion", "l_tmax")
    a_a: Num = _default("motion", "a_a")
    delta_a: Num = _default("motion", "delta_a")
    a_b: Num = _default("motion", "a_b")
    delta_b1: Num = _default("motion", "delta_b1")
    delta_b2: Num = _default("motion", "delta_b2")
    max_resample: Int = _default("motion", "max_resample")


class SensingParams(_Frozen):
    """UAV sensing (Eq 6), the false-alarm rate and the lock threshold."""

    gamma_d: Int = _default("sensing", "gamma_d")
    p_max: Num = _default("sensing", "p_max")
    p_min: Num = _default("sensing", "p_min")
    d_min: Num = _default("sensing", "d_min")
    d_max: Num = _default("sensing", "d_max")
    p_false: Num = Field(_default("sensing", "p_false"),
                           description="p^F: per UAV and step (per_uav) or per window cell and step (per_cell)")
    false_alarm: Literal["per_uav", "per_cell"] = _default("sensing", "false_alarm")
    false_alarm_edge: Literal["inside", "lost"] = Field(
        _default("sensing", "false_alarm_edge"),
        description="per_uav at the area's edge: the cell is drawn among the window cells inside the area, "
                    "or among all gamma_D^2 places (those outside are lost)")
    p_thold: Num = _default("sensing", "p_thold")
    likelihood: Literal["paper", "consistent"] = Field(
        _default("sensing", "likelihood"),
        description="the filter's likelihood (Eq 11-12): as printed with p^F = p_filter, or derived from the "
                    "false-alarm model")
    p_filter: Optional[Num] = Field(
        _DEFAULTS["sensing"].get("p_filter"),
        description="p^F of the paper's filter (likelihood = \"paper\"); unset: equal to p_false")


class MapParams(_Frozen):
    """The certainty and response maps (Eq 14-18) and the use of Eq 10."""

    eta_h: Num = _default("maps", "eta_h")
    eta_r1: Num = _default("maps", "eta_r1")
    eta_r2: Num = _default("maps", "eta_r2")
    predict: Bool = _default("maps", "predict")
    #: Opt-in fast physics of Eq 10: cells where |F| is below this take the stencil of no force (0: exact).
    force_cutoff: Num = _default("maps", "force_cutoff")
    #: Threads of each exact Eq 10 (world steps, the planner's predictions): 1, or 2 (a helper thread shares the rows; the same maps).
    threads: Int = _default("maps", "threads")
    prior: Literal["targets", "uniform"] = Field(
        _default("maps", "prior"),
        description="the initial probability map: from the targets' priors, or uniform (the UAVs' belief; "
                    "the true targets always start from `targets`)")


class MissionParams(_Frozen):
    """The search process's conventions (Table 2, Section 2.3)."""

    false_lock: Literal["detach", "resume"] = Field(
        _default("mission", "false_lock"),
        description="after a lock on an empty cell: detach and hold the cell (convention iv), or search on")


class PlannerParams(_OmitsUnset):
    """The MPC objective (Eq 19-25), how candidates are evaluated and who plans."""

    _omitted = ("coordination", "horizon")

    horizon: Optional[Int] = Field(
        None, description="N_K (the paper's 20 in Scenario.paper() and its presets); unset: horizon_flat if the "
                          "initial map is flat (no prior), else the paper's 20; read it as Scenario.horizon")
    horizon_flat: Int = Field(_default("planner", "horizon_flat"),
                              description="N_K of a scenario without planner.horizon whose initial map is flat "
                                          "(maps.prior = \"uniform\" or every target uniform; beyond the paper)")
    lambda_e: Num = _default("planner", "lambda_e")
    lambda_h: Num = _default("planner", "lambda_h")
    lambda_r: Num = _default("planner", "lambda_r")
    lambda_c: Num = _default("planner", "lambda_c")
    lambda_g: Num = Field(_default("planner", "lambda_g"),
                          description="lambda_G, weight of the guidance term beyond the paper (0: the paper's J)")
    mode: Literal["shared", "rollout"] = _default("planner", "mode")
    motion_cost: tuple[tuple[Num, ...], ...] = Field(
        tuple(_default("planner", "motion_cost")), description="9 x 9 C of Eq 24; empty = turn-angle default"
    )
    stay_cost: Num = Field(_default("planner", "stay_cost"), description="default C: a step spent in place")
    start_cost: Num = Field(_default("planner", "start_cost"), description="default C: moving off after a stay")
    threads: Int = _default("planner", "threads")
    coordination: Optional[Literal["central", "decentralised"]] = Field(
        None, description="one planner on the shared maps, or each UAV on its own maps (beyond the paper); "
                          "unset: decentralised with [comms], central without")
    warm_start: Literal["off", "shifted", "greedy", "both", "hold", "auto"] = Field(
        _default("planner", "warm_start"),
        description="seeds of the optimizer's first batch (not in the paper): the previous step's best candidate "
                    "(the plan shifted by one step), the greedy plan, both, each UAV's course held (hold), or none "
                    "(IGAFA only); auto, the default: hold with a prior, off on a flat map")


class IgafaParams(_Frozen):
    """IGAFA (Table 1)."""

    n_p: Int = _default("igafa", "n_p")
    n_it: Int = _default("igafa", "n_it")
    n_l: Int = _default("igafa", "n_l")
    p_c1: Num = _default("igafa", "p_c1")
    p_c2: Num = _default("igafa", "p_c2")
    p_m: Num = _default("igafa", "p_m")
    a_it: Num = _default("igafa", "a_it")
    b_it: Num = _default("igafa", "b_it")
    eta_w: Num = _default("igafa", "eta_w")
    use_weights: Bool = _default("igafa", "use_weights")


class BaselineParams(_Frozen):
    """The optimizers compared with IGAFA (Section 6.4); they share igafa.n_p and igafa.n_it."""

    ga_pc: Num = _default("baselines", "ga_pc")
    ga_pm: Num = _default("baselines", "ga_pm")
    ga_parents: Int = _default("baselines", "ga_parents")
    pso_w: Num = _default("baselines", "pso_w")
    pso_w_damp: Num = _default("baselines", "pso_w_damp")
    pso_c1: Num = _default("baselines", "pso_c1")
    pso_c2: Num = _default("baselines", "pso_c2")
    pso_vmax: Num = _default("baselines", "pso_vmax")
    de_f: Num = _default("baselines", "de_f")
    de_cr: Num = _default("baselines", "de_cr")
    abc_limit: Int = _default("baselines", "abc_limit")
    me_reject_revisits: Bool = Field(_default("baselines", "me_reject_revisits"),
                                     description="ME-GA/ME-PSO: reject plans that revisit a cell (Phung and Ha)")


class CommsParams(_OmitsUnset):
    """The communication model (``[comms]``, not in the paper; absent: ideal links,
    convention ii). Each step each message (one UAV to one neighbour) is lost with
    probability ``p_loss``; messages are relayed over at most ``hops`` links and
    arrive ``delay`` steps after they were sent. The links are drawn from the run's
    RNG; each UAV keeps its own maps fed by them, late readings applied at their own
    step (docs/assumptions.md, "Communication")."""

    _omitted = ("hops",)

    range: Num = Field(_COMMS["range"], description="largest distance of a direct link, metres (topology = \"range\")")
    p_loss: Num = Field(_COMMS["p_loss"], description="probability that one message is lost")
    delay: Int = Field(_COMMS["delay"], description="steps from sending to receiving a message")
    topology: Literal["range", "full", "ring"] = Field(
        _COMMS["topology"], description="who may talk directly: UAVs within range, every pair, or i with i - 1 and i + 1")
    hops: Optional[Int] = Field(_COMMS.get("hops"), description="the most links a message is relayed over; unset: any number")



class NormalPrior(_Frozen):
    """A 2-D normal prior of a target's start, truncated to the area."""

    kind: Literal["normal"] = "normal"
    mean: tuple[Num, Num]
    cov: tuple[tuple[Num, Num], tuple[Num, Num]]


class UniformPrior(_Frozen):
    """A uniform prior over the area (no prior information, Table 8)."""

    kind: Literal["uniform"] = "uniform"


Prior = Annotated[Union[NormalPrior, UniformPrior], Field(discriminator="kind")]


class UavParams(_OmitsUnset):
    """One UAV of ``uavs`` as a table (not in the paper): its own sensor (Eq 6,
    p^F) and its time in the mission; every unset field is the scenario's value."""

    position: tuple[Num, Num] = Field(description="start position [x, y], metres")
    gamma_d: Optional[Int] = Field(None, description="gamma_D of its window (odd); unset: sensing.gamma_d")
    p_max: Optional[Num] = Field(None, description="p^D_max of Eq 6; unset: sensing.p_max")
    p_min: Optional[Num] = Field(None, description="p^D_min of Eq 6; unset: sensing.p_min")
    d_min: Optional[Num] = Field(None, description="delta_Dmin of Eq 6, metres; unset: sensing.d_min")
    d_max: Optional[Num] = Field(None, description="delta_Dmax of Eq 6, metres; unset: sensing.d_max")
    p_false: Optional[Num] = Field(None, description="its p^F; unset: sensing.p_false")
    start_step: Optional[Int] = Field(None, description="the first step it flies in (0-based); unset: 0")
    endurance: Optional[Int] = Field(None, description="steps it flies from start_step, then it leaves; unset: to the end")



def _uav_kind(v: Any) -> str:
    return "table" if isinstance(v, (dict, UavParams)) else "position"


#: One entry of ``uavs``: a start position [x, y], metres, or a :class:`UavParams` table.
Uav = Annotated[Union[Annotated[tuple[Num, Num], Tag("position")], Annotated[UavParams, Tag("table")]],
                Discriminator(_uav_kind)]


def _default_targets() -> tuple:
    return tuple(NormalPrior(**t) for t in _DEFAULTS["targets"])


class Scenario(_Frozen):
    """A complete scenario. ``Scenario()`` is the paper's (3 UAVs, 2 targets)
    with the extensions beyond the paper at their recommended values (the
    guidance term, ``planner.lambda_g``, the horizon ``planner.horizon_flat``
    = 5 without a prior (the paper's 20 with one: :attr:`horizon`), and the
    warm start ``auto``: :attr:`warm_start`);
    ``Scenario.paper()`` is the paper's method exactly (lambda_g = 0,
    N_K = 20), as are the presets ``paper``, ``3v1`` ... ``6v4`` and their
    ``-noprior`` versions."""

    name: str = _DEFAULTS["name"]
    area: AreaParams = AreaParams()
    no_fly: tuple[NoFlyZone, ...] = ()
    motion: MotionParams = MotionParams()
    sensing: SensingParams = SensingParams()
    maps: MapParams = MapParams()
    uavs: tuple[Uav, ...] = tuple(tuple(u) for u in _DEFAULTS["uavs"])
    targets: tuple[Prior, ...] = Field(default_factory=_default_targets)
    steps: Int = _DEFAULTS["steps"]
    mission: MissionParams = MissionParams()
    planner: PlannerParams = PlannerParams()
    igafa: IgafaParams = IgafaParams()
    baselines: BaselineParams = BaselineParams()
    comms: Optional[CommsParams] = None

    def __init__(self, **data: Any) -> None:
        # Only here, not on the sections: a custom __init__ on a nested model
        # would make pydantic call it and lose the field's full path.
        try:
            super().__init__(**data)
        except ValidationError as e:
            raise _scenario_error(e) from None

    @model_validator(mode="after")
    def _check_ranges(self) -> "Scenario":
        # The core owns every range check; it raises uavsearch.ScenarioError.
        _core.normalize_scenario(self.to_json())
        return self

    # --- construction -------------------------------------------------------
    @classmethod
    def paper(cls) -> "Scenario":
        return cls.from_dict(_PAPER)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Scenario":
        return cls.model_validate(data)

    @classmethod
    def from_toml(cls, path: str | Path) -> "Scenario":
        from .files import LIMITS, read_text

        path = Path(path)
        if path.is_dir():
            raise ScenarioError(f"{path} is a directory: give a scenario .toml file or a preset name")
        text = read_text(path, LIMITS["toml"], "scenario TOML file", ScenarioError)  # never /dev/zero, a FIFO ...
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise ScenarioError(f"{path}: not a valid TOML file: {e}") from None
        data.setdefault("name", path.stem)
        return cls.from_dict(data)

    def replace(self, **changes: Any) -> "Scenario":
        """A copy with some top-level fields or dotted section fields changed,
        e.g. ``s.replace(**{"sensing.p_false": 0.0, "steps": 50})``. An unknown
        field, or a path through a value, is a ScenarioError naming it."""
        data = self.model_dump()
        for key, value in changes.items():
            node: Any = data
            section: Any = Scenario  # the model of `node`, for fields its dump leaves out unset
            parts = str(key).split(".")
            for i, part in enumerate(parts):
                here = ".".join(parts[: i + 1])
                if not isinstance(node, dict):
                    parent = ".".join(parts[:i])
                    raise ScenarioError(f"{key}: {parent} is a value, not a section with fields")
                fields = getattr(section, "model_fields", {})
                if part not in node and part not in fields:
                    known = ", ".join(sorted(set(node) | set(fields)))
                    raise ScenarioError(f"{here}: unknown scenario field; {'.'.join(parts[:i]) or 'the top level'} has {known}")
                if i + 1 < len(parts):
                    node = node[part]
                    section = fields[part].annotation if part in fields else None
            node[parts[-1]] = value
        return Scenario.from_dict(data)

    # --- export -------------------------------------------------------------
    def to_json(self) -> str:
        # Without [comms] the JSON (and the scenario's hash) is as it was before the section existed.
        return self.model_dump_json(exclude={"comms"} if self.comms is None else None)

    def to_toml(self) -> str:
        """Every value as TOML (a file a user can copy and edit)."""
        return toml_text(self.model_dump())

    @property
    def horizon(self) -> int:
        """N_K, the horizon the planners plan over, as the core decides it
        (``Scenario::horizon``): ``planner.horizon`` if set, else
        ``planner.horizon_flat`` if the initial map is flat (no prior), else
        the paper's 20. Records, replays and checks read N_K here, never from
        ``planner.horizon``."""
        return _core.scenario_horizon(self.to_json())

    @property
    def warm_start(self) -> str:
        """The warm start the planner uses, as the core decides it
        (``Scenario::warm_start``): ``planner.warm_start``, with ``"auto"``
        (the default) resolved to ``"hold"`` if the initial map has a prior
        and ``"off"`` if it is flat."""
        return _core.scenario_warm_start(self.to_json())

    @property
    def n_uavs(self) -> int:
        return len(self.uavs)

    def uav_position(self, i: int) -> tuple[float, float]:
        """The start position of UAV ``i``, metres (a plain entry or a table's ``position``)."""
        u = self.uavs[i]
        return tuple(u.position) if isinstance(u, UavParams) else tuple(u)  # type: ignore[return-value]

    def uav_gamma_d(self, i: int) -> int:
        """gamma_D of UAV ``i``'s window: its table's, else ``sensing.gamma_d``."""
        u = self.uavs[i]
        own = u.gamma_d if isinstance(u, UavParams) else None
        return int(self.sensing.gamma_d if own is None else own)

    def uav_flies(self, i: int, k: int) -> bool:
        """Whether UAV ``i`` flies in step ``k`` (0-based): start_step <= k < start_step + endurance,
        the core's rule (scenario/uav.rs, ``World.active``), for pictures and summaries of past runs."""
        u = self.uavs[i]
        if not isinstance(u, UavParams):
            return True
        start = u.start_step or 0
        return k >= start and (u.endurance is None or k - start < u.endurance)

    @property
    def max_window(self) -> int:
        """The cells of the largest UAV window, gamma_D^2 (a record's alarms per UAV and step)."""
        return max(self.uav_gamma_d(i) for i in range(self.n_uavs)) ** 2

    @property
    def n_targets(self) -> int:
        return len(self.targets)


def preset_names() -> list[str]:
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def load_scenario(name_or_path: str | Path | None = None) -> Scenario:
    """A preset by name (see ``preset_names()``), a TOML file, or the paper's."""
    if name_or_path is None:
        return Scenario.paper()
    candidate = Path(name_or_path)
    if candidate.is_dir():
        raise ScenarioError(f"{candidate} is a directory: give a scenario .toml file or a preset name")
    if candidate.suffix == ".toml" or candidate.exists():
        if not candidate.exists():
            raise FileNotFoundError(f"scenario file not found: {candidate}")
        return Scenario.from_toml(candidate)
    preset = PRESET_DIR / f"{name_or_path}.toml"
    if not preset.exists():
        raise FileNotFoundError(
            f"unknown scenario {str(name_or_path)!r}: give a .toml file or one of {', '.join(preset_names())}"
        )
    return Scenario.from_toml(preset)


def toml_text(data: dict[str, Any], comments: tuple[str, ...] | list[str] = ()) -> str:
    """``data`` as TOML, written by a TOML library (tomlkit): every string
    escaped as TOML requires, so no value can add a line or a key. Each of
    ``comments`` heads the file as a ``#`` line (any line break or control
    character in it written as an escape)."""
    def plain(v: Any) -> Any:  # tuples as lists, tomlkit's sequences
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items() if x is not None}  # TOML has no null
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        return v

    doc = tomlkit.document()
    for c in comments:
        doc.add(tomlkit.comment("".join(ch if ch.isprintable() else ch.encode("unicode_escape").decode("ascii")
                                        for ch in str(c))))
    doc.update(plain(data))
    return tomlkit.dumps(doc)
