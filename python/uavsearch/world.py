"""A stepping world for Python: create it from a scenario and a seed, step it
with one control per UAV, and read the maps, positions and alarms as numpy arrays.
"""

from __future__ import annotations

import numpy as np

from . import _core
from ._core import ScenarioError, WorldError
from .scenario import Scenario


def _flat(values) -> list:
    """A flat list of the values as given (numpy integers stay integers; no casting)."""
    if isinstance(values, np.ndarray):
        return values.reshape(-1).tolist()
    return values

#: The nine controls, 0-based: eight neighbours counter-clockwise from east, then stay.
CONTROLS = ("E", "NE", "N", "NW", "W", "SW", "S", "SE", "stay")
STAY = 8
#: (d_col, d_row) of each control.
CONTROL_STEPS = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (0, 0))


class World:
    """The search world of a scenario (Sections 2-3), stepped in the Rust core.

    Each :meth:`step` does, in order: the UAVs move; the targets move (Eq 1-5);
    the probability map is predicted (Eq 10); each UAV senses (Eq 6); the maps
    are updated (Eq 11-18).
    """

    def __init__(self, scenario: Scenario | None = None, seed: int = 0):
        self.scenario = scenario if scenario is not None else Scenario.paper()
        self._w = _core.World(self.scenario.to_json(), seed)
        self.seed = int(seed)

    @classmethod
    def _wrap(cls, core, scenario: Scenario, seed: int) -> "World":
        """A World around a core world (a copy the core made)."""
        w = cls.__new__(cls)
        w.scenario, w._w, w.seed = scenario, core, int(seed)
        return w

    def clone(self) -> "World":
        """An independent copy: same maps, positions and random streams, so it
        steps exactly as this world would (for rollouts)."""
        return World._wrap(self._w.clone(), self.scenario, self.seed)

    def __copy__(self) -> "World":
        return self.clone()

    def __deepcopy__(self, memo) -> "World":
        return self.clone()

    def __getstate__(self) -> dict:
        # The whole state (floats by their bits), so an unpickled world steps
        # exactly as this one: for multiprocessing.
        return {"scenario": self.scenario, "seed": self.seed, "state": self._w.to_state()}

    def __setstate__(self, state: dict) -> None:
        self.scenario, self.seed = state["scenario"], int(state["seed"])
        self._w = _core.World.from_state(state["state"])

    def step(self, controls) -> "World":
        """Apply one control (0..8, an integer) per UAV, shape (N_U,). Returns ``self``."""
        if isinstance(controls, np.ndarray) and controls.ndim != 1:
            raise WorldError(f"controls: expected shape ({len(self.scenario.uavs)},), one control per UAV, "
                             f"got shape {controls.shape}")
        self._w.step(_flat(controls))
        return self

    def set_targets(self, positions) -> None:
        """Place the true targets by hand (shape (N_T, 2), metres)."""
        try:
            p = np.ascontiguousarray(positions, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise WorldError(f"positions: expected numbers of shape (N_T, 2): {e}") from None
        self._w.set_targets(p)

    @property
    def step_count(self) -> int:
        return self._w.step_count

    @property
    def probability(self) -> np.ndarray:
        """p_mn on the fine grid, shape (M_y, M_x)."""
        return self._w.probability

    @property
    def certainty(self) -> np.ndarray:
        """chi on the mission grid, shape (N_y, N_x)."""
        return self._w.certainty

    @property
    def response(self) -> np.ndarray:
        """psi on the mission grid, shape (N_y, N_x)."""
        return self._w.response

    @property
    def existence(self) -> np.ndarray:
        """P(T_rc) of Eq 7 on the mission grid."""
        return self._w.existence

    @property
    def uav_cells(self) -> np.ndarray:
        return self._w.uav_cells

    @property
    def uav_positions(self) -> np.ndarray:
        """UAV positions (cell centres), shape (N_U, 2), metres."""
        return self._w.uav_positions

    @property
    def headings(self) -> np.ndarray:
        """Unit heading of each UAV's last move (zero if it stayed), shape (N_U, 2)."""
        return self._w.headings

    @property
    def target_positions(self) -> np.ndarray:
        """True target positions, shape (N_T, 2), metres."""
        return self._w.target_positions

    @property
    def target_cells(self) -> np.ndarray:
        return self._w.target_cells

    @property
    def free_mask(self) -> np.ndarray:
        """Free mission cells, shape (N_y, N_x), row 0 at y = 0: False where
        area.boundary or a no-fly zone masks the cell (all True on the square)."""
        return _core.free_mask(self.scenario.to_json())

    @property
    def alarms(self) -> np.ndarray:
        """Last step's alarms, shape (N_U, gamma_D, gamma_D): 1, 0, or -1 outside the grid (or not read).
        With UAVs of different gamma_D (``uavs`` tables) the side is the largest, each window centred."""
        return self._w.alarms

    @property
    def window_pd(self) -> np.ndarray:
        """p^D of each place in the scenario's detection window (Eq 6), shape (gamma_D, gamma_D)."""
        return self._w.window_pd

    def uav_window_pd(self, uav: int) -> np.ndarray:
        """p^D of each place in UAV ``uav``'s own window (Eq 6 with its sensor, ``uavs`` tables)."""
        if isinstance(uav, (bool, np.bool_)) or not isinstance(uav, (int, np.integer)) \
                or not 0 <= uav < self.scenario.n_uavs:
            raise WorldError(f"uav = {uav!r} is out of range: must be an integer in [0, {self.scenario.n_uavs - 1}]")
        return self._w.uav_window_pd(int(uav))

    @property
    def links(self) -> list[list[bool]] | None:
        """With ``[comms]``: the last step's direct links, ``links[i][j]`` = a message from UAV i
        reached UAV j (drawn from the run's RNG); None without ``[comms]`` or before the first step."""
        return self._w.links

    def own_maps(self, uav: int) -> dict[str, np.ndarray]:
        """UAV ``uav``'s own maps, as ``probability`` (M_y, M_x), ``certainty`` and ``response``
        (N_y, N_x): with ``[comms]`` each UAV's, fed by its readings and the ones the links
        delivered (docs/assumptions.md, "Communication"); without it the shared maps."""
        if isinstance(uav, (bool, np.bool_)) or not isinstance(uav, (int, np.integer)) \
                or not 0 <= uav < self.scenario.n_uavs:
            raise WorldError(f"uav = {uav!r} is out of range: must be an integer in [0, {self.scenario.n_uavs - 1}]")
        p, c, r = self._w.own_maps(int(uav))
        return {"probability": p, "certainty": c, "response": r}

    @property
    def active(self) -> list[bool]:
        """Which UAVs fly in the coming step: all, unless a ``uavs`` table sets start_step or endurance."""
        return list(self._w.active)

    @property
    def last_controls(self) -> list[int]:
        """Each UAV's last control (8 = stay before the first step)."""
        return list(self._w.last_controls)

    def _searching(self, searching) -> list[int]:
        return list(range(len(self.scenario.uavs))) if searching is None else _flat(searching)

    def objective(self, controls, *, searching=None, mode: str | None = None, driving=None) -> float:
        """J of Eq 25 for a plan from the current state.

        ``controls`` has shape (N_S, N_K): one row of controls per searching UAV
        (all UAVs unless ``searching`` is given). ``mode`` is "shared" or
        "rollout" (default: the scenario's); ``driving`` (shared mode) is the
        plan that drives the shared prediction, same shape, default: hold.
        """
        c = np.asarray(controls).reshape(-1).tolist() if not isinstance(controls, (str, bytes)) else controls
        d = None if driving is None else (np.asarray(driving).reshape(-1).tolist()
                                          if not isinstance(driving, (str, bytes)) else driving)
        return self._w.objective(c, self._searching(searching), mode or self.scenario.planner.mode, d)

    #: The sections a planning step may change (World.plan_once).
    PLAN_SECTIONS = ("planner", "igafa", "baselines")

    def plan_once(self, method: str, *, seed: int = 0, step: int | None = None, searching=None,
                  options: dict | None = None) -> dict:
        """One planning step of ``method`` from the current state by a fresh
        planner, as a mission's planner would plan at step ``step`` (default: the
        world's) of a mission on ``seed`` (the same random stream), but with no
        previous plan: in shared mode the prediction holds the UAVs in place.
        ``options`` change the planner, optimizer and baseline parameters
        (``{"igafa.n_it": 90, "planner.horizon": 10}``). Returns the best J, its
        plan (N_S, N_K), the convergence curve and the candidates evaluated."""
        opts = dict(options or {})
        bad = [k for k in opts if str(k).split(".")[0] not in self.PLAN_SECTIONS]
        if bad:
            raise ScenarioError(f"{bad[0]}: World.plan_once changes only the {', '.join(self.PLAN_SECTIONS)} sections")
        params = self.scenario.replace(**opts).to_json() if opts else None
        idx = self._searching(searching)
        out = self._w.plan_once(str(method), idx, self.step_count if step is None else int(step), int(seed), params)
        out["plan"] = np.frombuffer(bytes(out["plan"]), dtype=np.uint8).astype(np.int64).reshape(len(idx), -1)
        return out

    def decode_priority(self, genes, *, searching=None) -> np.ndarray:
        """The controls (N_S, N_K) a priority list of cells decodes to (Section 5.1.1)."""
        idx = self._searching(searching)
        g = np.asarray(genes).reshape(-1).tolist() if not isinstance(genes, (str, bytes)) else genes
        out = self._w.decode_priority(g, idx)
        return np.frombuffer(bytes(out), dtype=np.uint8).astype(np.int64).reshape(len(idx), -1)

    def legal_controls(self, uav: int) -> list[int]:
        """Controls that keep UAV ``uav`` inside the grid and off masked cells
        (outside area.boundary, in a no-fly zone), the rule ``step`` applies
        (ignoring other UAVs; ``step`` refuses two UAVs ending in one cell)."""
        nx = int(round(self.scenario.area.width / self.scenario.area.l_u))
        ny = int(round(self.scenario.area.height / self.scenario.area.l_u))
        if isinstance(uav, (bool, np.bool_)) or not isinstance(uav, (int, np.integer)) \
                or not 0 <= uav < len(self.scenario.uavs):
            raise WorldError(f"uav = {uav!r} is out of range: must be an integer in [0, {len(self.scenario.uavs) - 1}]")
        if not hasattr(self, "_free"):
            self._free = self.free_mask
        r, c = divmod(int(self.uav_cells[uav]), nx)
        return [u for u, (dc, dr) in enumerate(CONTROL_STEPS)
                if 0 <= r + dr < ny and 0 <= c + dc < nx and self._free[r + dr, c + dc]]
