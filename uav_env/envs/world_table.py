"""World table for the compiled env kernels: scenarios (and, for discrete actions, their planning grids) packed
into a few flat arrays that :mod:`uav_env.envs._env_kernels` steps many UAVs over at once.

A :class:`World` is one scenario's packed parts (built once per scenario and cached while the scenario lives),
optionally with a shaping potential (:func:`with_potential`); :class:`WorldTable` concatenates several worlds so
that each env of a batch can fly its own scenario. The kernels take the named tuples :class:`Tables` (the world
table), :class:`State` (per-env state) and :class:`StepOut` (per-env outputs) instead of rows of positional arrays.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from uav_env.envs import _env_kernels as K
from uav_env.world.columns import N_COLUMNS, NoFlyColumn, SphereColumn, ThreatColumn
from uav_env.world.fields import packed_threat_rows
from uav_env.world.grid import PlanningGrid, heading_index, planning_grid
from uav_env.world.objective import KIND_CODE
from uav_env.world.scenario import Scenario


class Tables(NamedTuple):
    """The world table as the kernels take it (see :mod:`uav_env.envs._env_kernels` for the layout)."""

    fpar: np.ndarray
    ipar: np.ndarray
    heights: np.ndarray
    objs: np.ndarray
    gbits: np.ndarray
    phi: np.ndarray


class State(NamedTuple):
    """Per-env state: ``fst`` (n, N_FST) float64 and ``ist`` (n, N_IST) int64, columns ``FS_*`` and ``IS_*``; ``wst``
    (n, N_WST) float64 the weather the env meets (columns ``WS_*``: turbulence, gusts; the envs reset it at the
    start of an episode when they have such weather; the observation's wind sensor reads it; None where a kernel
    that neither flies legs nor observes is called, the masks)."""

    fst: np.ndarray
    ist: np.ndarray
    wst: np.ndarray | None = None

    @classmethod
    def zeros(cls, n: int) -> State:
        return cls(np.zeros((n, K.N_FST)), np.zeros((n, K.N_IST), dtype=np.int64), np.zeros((n, K.N_WST)))

    @property
    def position(self) -> np.ndarray:
        """(n, 3) metres."""
        return self.fst[:, K.FS_X : K.FS_Z + 1]

    @property
    def time_s(self) -> np.ndarray:
        """(n,) flight time, seconds."""
        return self.fst[:, K.FS_T]

    @property
    def steps(self) -> np.ndarray:
        """(n,) steps taken in the episode."""
        return self.ist[:, K.IS_STEP]


class StepOut(NamedTuple):
    """Per-env outputs of a step: ``obs`` (n, size) float32, ``outf`` (n, N_OUTF) float64 columns ``O_REWARD``,
    ``O_COST``, ``O_GOAL``, ``O_CRASH``, ``O_THREAT``, ``O_SHAPING`` and ``outi`` (n, N_OUTI) int64 columns
    ``O_CODE`` (collision code), ``O_SUCCESS``."""

    obs: np.ndarray
    outf: np.ndarray
    outi: np.ndarray

    @classmethod
    def zeros(cls, n: int, obs_size: int) -> StepOut:
        return cls(
            np.zeros((n, obs_size), dtype=np.float32), np.zeros((n, K.N_OUTF)), np.zeros((n, K.N_OUTI), np.int64)
        )


@dataclass(frozen=True, eq=False)
class World:
    """One scenario packed for the kernels.

    Attributes:
        scenario: the scenario.
        grid: its planning grid at t = 0 (None unless built for discrete actions).
        fpar, ipar: (NF,) float64 and (NI,) int64 parameter rows (column constants in ``_env_kernels``).
        heights: flat float64 terrain heights (row-major ``heights[i, j]``), then the packed wind when there is one.
        objs: (n_objects, N_COLUMNS) float64 threat rows, then spheres, then no-fly zones (uav_env.world.columns).
        gbits: flat uint8 grid bits (bit 0 free, bit 1 layer_ok), empty without a grid.
        reset_f: (N_FST,) start state (x, y, z, psi; gamma, t, phi and the last action 0) for continuous actions;
            reset_fd for discrete ones.
        reset_i: (4,) start voxel and lattice heading [i, j, k, h] (zeros without a grid).
        phi: flat float64 shaping potential in legs (empty without shaping; layout ``ipar[I_PHIKIND]``).
    """

    scenario: Scenario
    grid: PlanningGrid | None
    fpar: np.ndarray
    ipar: np.ndarray
    heights: np.ndarray
    objs: np.ndarray
    gbits: np.ndarray
    reset_f: np.ndarray
    reset_fd: np.ndarray
    reset_i: np.ndarray
    phi: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))


def world_of(scenario: Scenario, discrete: bool) -> World:
    """The World of a scenario (with its planning grid when ``discrete``), cached on the scenario."""
    return scenario.cached(("env_world", discrete), lambda: _build_world(scenario, discrete))


def _build_world(s: Scenario, discrete: bool) -> World:
    lim = s.limits
    if discrete and lim.max_turn_deg < 45.0:
        raise ValueError(
            f"discrete actions turn by 45 deg, but scenario {s.name!r} has limits.max_turn_deg={lim.max_turn_deg}; "
            "it must be >= 45 for UAVTerrainDiscrete-v0"
        )
    k1 = s.weights[0]
    cells = packed_threat_rows(s.threat_fields)  # the threat rows of every field (uav_env.world.fields)
    spheres = np.zeros((len(s.spheres), N_COLUMNS))
    for row, sp in zip(spheres, s.spheres, strict=True):
        row[[SphereColumn.CX, SphereColumn.CY, SphereColumn.CZ, SphereColumn.R]] = (*sp.center, sp.radius)
    nofly = np.zeros((len(s.no_fly), N_COLUMNS))
    for row, z in zip(nofly, s.no_fly, strict=True):
        cols = [NoFlyColumn.CX, NoFlyColumn.CY, NoFlyColumn.R, NoFlyColumn.FLOOR, NoFlyColumn.TOP]
        row[cols] = (*z.center, z.radius, z.floor, z.top)
    threat_rows = np.zeros((len(cells), N_COLUMNS))
    threat_rows[:, : cells.shape[1]] = cells
    objs = np.concatenate([threat_rows, spheres, nofly]).astype(np.float64)
    fpar = np.zeros(K.NF)
    fpar[K.F_PDEAD] = -math.inf
    ipar = np.zeros(K.NI, dtype=np.int64)
    ter = s.terrain
    fpar[[K.F_DX, K.F_DY]] = ter.cell_size
    fpar[[K.F_W, K.F_H]] = ter.extent
    fpar[K.F_CLEAR], fpar[K.F_CEIL], fpar[K.F_STEP] = lim.min_clearance_m, lim.ceiling_m, lim.step_m
    fpar[K.F_SPEED], fpar[K.F_TURN] = lim.speed_mps, lim.max_turn
    fpar[K.F_CLIMB], fpar[K.F_DIVE], fpar[K.F_SPACING] = lim.max_climb, lim.max_dive, s.sample_spacing
    fpar[[K.F_K1, K.F_K2, K.F_K3]] = s.weights
    fpar[[K.F_GX, K.F_GY, K.F_GZ]] = s.goal
    e_level = s.airframe.level_energy_per_m(lim.speed_mps)
    fpar[K.F_SCALE] = s.objective.scale(lim.step_m, k1, lim.speed_mps, e_level)  # one level still-air leg's cost
    fpar[K.F_OBJ] = KIND_CODE[s.objective.kind]
    fpar[[K.F_OW0, K.F_OW1, K.F_OW2]] = s.objective.weights
    fpar[K.F_ELEV] = e_level
    fpar[[K.F_AT0, K.F_AKV, K.F_AW, K.F_AVETA]] = s.airframe.at_airspeed(lim.speed_mps)
    ipar[K.I_NX], ipar[K.I_NY] = ter.shape
    nc, ns = len(cells), len(spheres)
    ipar[K.I_COFF], ipar[K.I_CN] = 0, nc
    ipar[K.I_SOFF], ipar[K.I_SN] = nc, ns
    ipar[K.I_NOFF], ipar[K.I_NN] = nc + ns, len(nofly)
    moving = bool(np.any(cells[:, [ThreatColumn.VX, ThreatColumn.VY]] != 0.0))
    ipar[K.I_DYNW] = int(moving)
    d = s.goal - s.start
    bearing = math.atan2(d[1], d[0])
    reset_f = np.zeros(K.N_FST)
    reset_f[[K.FS_X, K.FS_Y, K.FS_Z, K.FS_PSI]] = (*s.start, bearing)
    reset_fd = reset_f.copy()
    reset_i = np.zeros(4, dtype=np.int64)
    grid = None
    gbits = np.zeros(0, dtype=np.uint8)
    if discrete:
        grid = planning_grid(s)
        start, goal = grid.nearest_free(s.start), grid.nearest_free(s.goal)
        if start is None or goal is None:
            which = "start" if start is None else "goal"
            raise ValueError(f"scenario {s.name!r}: no free planning-grid voxel near the {which}")
        # Drifting weather: the kernel tests cores at the current time, so the mask holds the static world only.
        mask_grid = PlanningGrid.from_scenario(s.replace(weather=(), fields=())) if moving else grid
        gbits = (mask_grid.free.astype(np.uint8) | (mask_grid.layer_ok.astype(np.uint8) << 1)).ravel()
        ipar[[K.I_GNX, K.I_GNY, K.I_GNZ]] = grid.shape
        ipar[[K.I_GOALI, K.I_GOALJ, K.I_GOALK]] = goal
        fpar[[K.F_GDX, K.F_GDY, K.F_GDZ]] = grid.cell
        fpar[K.F_GZ0] = grid.origin[2]
        h0 = heading_index(bearing)
        reset_i = np.array([*start, h0], dtype=np.int64)
        reset_fd = np.zeros(K.N_FST)
        reset_fd[[K.FS_X, K.FS_Y, K.FS_Z, K.FS_PSI]] = (*grid.to_point(np.array(start)), h0 * math.pi / 4)
    heights = np.ascontiguousarray(ter.heights, dtype=np.float64).ravel()
    fpar[K.F_VMIN] = lim.min_ground_speed_mps
    if s.wind_fields:  # the packed forecast wind, after the terrain heights (see _env_kernels)
        wg = s.wind_grid()
        ipar[K.I_WREL] = heights.size
        ipar[[K.I_WNT, K.I_WNX, K.I_WNY, K.I_WNZ]] = wg.values.shape[:4]
        fpar[[K.F_WDX, K.F_WDY]] = wg.dx, wg.dy
        heights = np.concatenate([heights, wg.flat()])
    return World(s, grid, fpar, ipar, heights, objs, gbits, reset_f, reset_fd, reset_i)


class _Arena:
    """The big per-world arrays of a table (heights, objects, grid bits, potentials), with room to append worlds
    so that a table of mostly the same worlds is built without copying them again (:meth:`WorldTable.updated`).
    Appends only: a row written for a world stays as it is while any table built on the arena uses it."""

    def __init__(self, need: np.ndarray) -> None:
        self.cap = need.copy()
        self.heights = np.zeros(need[0])
        self.objs = np.zeros((need[1], N_COLUMNS))
        self.gbits = np.zeros(need[2], dtype=np.uint8)
        self.phi = np.zeros(need[3])
        self.used = np.zeros(4, dtype=np.int64)

    def place(self, w: World) -> np.ndarray:
        """Append ``w``'s arrays; their offsets (heights, objects, grid bits, potential)."""
        at = self.used.copy()
        self.heights[at[0] : at[0] + w.heights.size] = w.heights
        self.objs[at[1] : at[1] + len(w.objs)] = w.objs
        self.gbits[at[2] : at[2] + w.gbits.size] = w.gbits
        self.phi[at[3] : at[3] + w.phi.size] = w.phi
        self.used += _sizes(w)
        return at


def _sizes(w: World) -> np.ndarray:
    return np.array([w.heights.size, len(w.objs), w.gbits.size, w.phi.size], dtype=np.int64)


class WorldTable:
    """Several worlds concatenated into the kernels' arrays; ``index[id(world)]`` is a world's row.

    Args:
        worlds: the worlds (repeats are packed once).
        spare: room left in the big arrays for appended worlds, as a fraction of their size (see :meth:`updated`).
    """

    def __init__(self, worlds: list[World], spare: float = 0.0) -> None:
        unique = _unique(worlds)
        need = sum((_sizes(w) for w in unique), np.zeros(4, dtype=np.int64))
        arena = _Arena((need * (1.0 + spare)).astype(np.int64) + 1)  # +1: a zero sentinel row in each array
        self._build(unique, arena, {id(w): arena.place(w) for w in unique})

    def updated(self, worlds: list[World]) -> WorldTable:
        """The table of ``worlds``, sharing this table's big arrays: only the worlds that are not in it yet are
        copied, appended after the rows in use (this table stays valid). When they do not fit, a new table with
        room for as many again (``spare=1``) is built, which also drops the rows of worlds no longer used."""
        unique = _unique(worlds)
        arena = self._arena
        new = [w for w in unique if id(w) not in self._offsets]
        add = sum((_sizes(w) for w in new), np.zeros(4, dtype=np.int64))
        if (arena.used + add + 1 > arena.cap).any():
            return WorldTable(unique, spare=1.0)
        offsets = {id(w): self._offsets[id(w)] for w in unique if id(w) in self._offsets}
        offsets.update({id(w): arena.place(w) for w in new})
        table = object.__new__(WorldTable)
        table._build(unique, arena, offsets)
        return table

    def _build(self, unique: list[World], arena: _Arena, offsets: dict[int, np.ndarray]) -> None:
        self.worlds = unique
        self.index = {id(w): i for i, w in enumerate(unique)}
        self._arena, self._offsets = arena, offsets
        off = np.array([offsets[id(w)] for w in unique], dtype=np.int64).reshape(-1, 4)
        self.fpar = np.stack([w.fpar for w in unique])
        self.ipar = np.stack([w.ipar for w in unique])
        self.ipar[:, K.I_HOFF] = off[:, 0]
        for col in (K.I_COFF, K.I_SOFF, K.I_NOFF):
            self.ipar[:, col] += off[:, 1]
        self.ipar[:, K.I_GOFF] = off[:, 2]
        self.ipar[:, K.I_PHIOFF] = off[:, 3]
        self.heights, self.objs, self.gbits, self.phi = arena.heights, arena.objs, arena.gbits, arena.phi
        self.reset_f = np.stack([w.reset_f for w in unique])
        self.reset_fd = np.stack([w.reset_fd for w in unique])
        self.reset_i = np.stack([w.reset_i for w in unique])
        self.tables = Tables(self.fpar, self.ipar, self.heights, self.objs, self.gbits, self.phi)

    def args(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(fpar, ipar, heights, objs, gbits), the leaf kernels' arrays."""
        return self.fpar, self.ipar, self.heights, self.objs, self.gbits


def _unique(worlds: list[World]) -> list[World]:
    seen: set[int] = set()
    return [w for w in worlds if not (id(w) in seen or seen.add(id(w)))]  # type: ignore[func-returns-value]


def with_potential(world: World, values: np.ndarray, palt_legs: float = 0.0, dead_below: float = -math.inf) -> World:
    """``world`` with a shaping potential: ``values`` in legs (higher is closer to the goal, finite), either
    (gnx, gny) per column of the planning grid (PHI_COLUMN, plus ``-palt_legs`` per layer below the goal's) or
    (gnx, gny, gnz, 8) per voxel and lattice heading (PHI_STATE). ``dead_below``: a PHI_STATE state whose value is
    below it is a dead end, from which the goal cannot be reached (the discrete env's ``dead_end_masks``); -inf
    when the potential does not know. The world's planning grid geometry is filled in (a continuous world has none
    otherwise); the start states get their potential."""
    from uav_env.envs import _step_kernels as S

    grid = world.grid if world.grid is not None else planning_grid(world.scenario)
    v = np.ascontiguousarray(values, dtype=np.float64)
    if v.shape == grid.shape[:2]:
        kind = K.PHI_COLUMN
    elif v.shape == (*grid.shape, 8):
        kind = K.PHI_STATE
    else:
        raise ValueError(f"potential shape {v.shape} must be the grid's columns {grid.shape[:2]} or {(*grid.shape, 8)}")
    if not np.isfinite(v).all() or not math.isfinite(palt_legs):
        raise ValueError("potential values and palt_legs must be finite (replace unreachable states first)")
    fpar, ipar = world.fpar.copy(), world.ipar.copy()
    ipar[[K.I_GNX, K.I_GNY, K.I_GNZ]] = grid.shape
    fpar[[K.F_GDX, K.F_GDY, K.F_GDZ]] = grid.cell
    fpar[K.F_GZ0] = grid.origin[2]
    if world.grid is None:  # the goal voxel of the altitude term (a discrete world has it already)
        goal = grid.nearest_free(world.scenario.goal)
        ipar[[K.I_GOALI, K.I_GOALJ, K.I_GOALK]] = goal if goal is not None else grid.to_index(world.scenario.goal)
    ipar[K.I_PHIKIND] = kind
    fpar[K.F_PALT] = palt_legs if kind == K.PHI_COLUMN else 0.0
    if not (isinstance(dead_below, int | float) and not math.isnan(dead_below) and dead_below < math.inf):
        raise ValueError(f"dead_below={dead_below!r} must be a number < inf (-inf: no dead ends known)")
    if kind == K.PHI_COLUMN and dead_below != -math.inf:
        raise ValueError("dead_below needs a per-state potential (gnx, gny, gnz, 8); a column potential has none")
    fpar[K.F_PDEAD] = dead_below
    out = dataclasses.replace(
        world, fpar=fpar, ipar=ipar, phi=v.ravel(), reset_f=world.reset_f.copy(), reset_fd=world.reset_fd.copy()
    )
    one = WorldTable([out]).tables
    for rf, discrete in ((out.reset_f, False), (out.reset_fd, True)):
        rf[K.FS_PHI] = S.potential(one.fpar, one.ipar, one.phi, 0, discrete, rf[0], rf[1], rf[2], rf[3], *out.reset_i)
    return out


def reset_states(table: WorldTable, world_ids: np.ndarray, discrete: bool, state: State, idx: np.ndarray) -> None:
    """Put envs ``idx`` (index array or bool mask) at the start of their worlds ``world_ids[idx]``, in place."""
    wid = world_ids[idx]
    state.fst[idx] = (table.reset_fd if discrete else table.reset_f)[wid]
    state.ist[idx, : K.IS_H + 1] = table.reset_i[wid]
    state.ist[idx, K.IS_STEP] = 0
    state.ist[idx, K.IS_WORLD] = wid
