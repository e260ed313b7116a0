"""Planners as reward shapers: potential-based shaping F = gamma * Phi(s') - Phi(s) (Ng, Harada and Russell 1999),
which leaves the optimal policy unchanged. Phi is in legs (the reward's scale, ``-cost / scale`` with the
objective's scale: ``k1 * step_m`` for the ISAA cost):

- ``"isaa-field"``: -cost_to_go / (k1 * step_m) at the UAV's voxel and lattice heading (the ISAA field of
  ``planners.search.cost_to_go``; states the field cannot reach, the dead ends, get one leg less than the field's
  worst finite value, and the packed world marks them for the discrete env's ``dead_end_masks``);
- ``"bestcost-field"``: ISAA's best-cost grid heuristic (``planners.search.heuristics``) per column plus its altitude
  term k2 * (climb still needed to the goal's layer), a lower bound of the cost to go that costs milliseconds instead
  of the exact field's second; under another objective than the ISAA cost, the same relaxation priced by the flight
  model in the forecast wind (:mod:`agents.bestcost`: for ``"time"``, the seconds to the goal at the ground speed),
  its altitude term the objective's share of the ISAA climb;
- ``"<planner>-path"`` (``isaa-path``, ``eaco-path``, ``fluid-path``): progress along that planner's path,
  -(remaining arc length + distance to the path) / step_m.

Both are computed once per reset (cached per scenario). Phi of a terminal state is 0, as the theorem asks for
episodic tasks; truncation keeps Phi. The term goes into ``info["reward_terms"]["shaping"]``.

The two field shapings also run inside the env's compiled step (no Python per step): :func:`potential_arrays` gives
the arrays that ``uav_env.envs.world_table.with_potential`` packs, and the Python potentials here read the same
arrays the same way, so the wrapper and the kernel agree bit for bit. The ``*-path`` shapings stay Python wrappers
(the slow ones: a projection on the path per step).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from agents.reference import PathProjection, uav_state
from uav_env.envs.potentials import register_potential
from uav_env.world.grid import heading_index
from uav_env.world.scenario import Scenario

Potential = Callable[[np.ndarray, float], float]
_PATH_PLANNERS = {"isaa-path": "isaa", "eaco-path": "eaco-csi", "fluid-path": "fluid"}
FIELD_KINDS = ("isaa-field", "bestcost-field")
KINDS = (*FIELD_KINDS, *_PATH_PLANNERS)


def _scale(scenario: Scenario) -> float:
    """The reward's unit: the cost of one level still-air leg under the scenario's objective (``k1 * step_m`` for
    the ISAA cost, ``step_m / speed_mps`` seconds for the flight time, ...)."""
    lim = scenario.limits
    e_level = scenario.airframe.level_energy_per_m(lim.speed_mps)
    return scenario.objective.scale(lim.step_m, scenario.weights[0], lim.speed_mps, e_level)


def _finite(values: np.ndarray) -> np.ndarray:
    """Unreachable (infinite) entries get the worst finite value (0 when there is none)."""
    finite = values[np.isfinite(values)]
    return np.where(np.isfinite(values), values, float(finite.max()) if finite.size else 0.0)


def potential_arrays(scenario: Scenario, kind: str) -> tuple[np.ndarray, float, float]:
    """(values, palt_legs, dead_below) of a field shaping, in legs, as ``uav_env.envs.world_table.with_potential``
    packs them: ``"isaa-field"`` (gnx, gny, gnz, 8) = -cost_to_go / scale, its dead ends (infinite cost to go)
    one leg below the worst finite value and ``dead_below`` half a leg below it; ``"bestcost-field"`` (gnx, gny) =
    -best-cost grid / scale with ``palt_legs`` = k2 * layer height / scale per layer below the goal's, and no
    dead ends (-inf). Cached on the scenario."""
    if kind not in FIELD_KINDS:
        raise ValueError(f"shaping={kind!r} has no in-kernel field; field shapings are {list(FIELD_KINDS)}")
    return scenario.cached(("potential_arrays", kind), lambda: _potential_arrays(scenario, kind))


def _potential_arrays(scenario: Scenario, kind: str) -> tuple[np.ndarray, float, float]:
    scale = _scale(scenario)
    if kind == "isaa-field":
        from planners.search.cost_to_go import scenario_cost_to_go

        ctg = scenario_cost_to_go(scenario, "isaa").values
        finite = np.isfinite(ctg)
        worst = float(ctg[finite].max()) / scale if finite.any() else 0.0
        return np.where(finite, -ctg / scale, -worst - 1.0), 0.0, -worst - 0.5
    from planners.search.heuristics import best_cost_grid
    from uav_env.world.grid import planning_grid

    grid = planning_grid(scenario)
    goal = grid.nearest_free(scenario.goal)
    if goal is None:
        h = np.zeros(grid.shape[:2])
    elif scenario.objective.kind == "isaa":
        h = best_cost_grid(grid, goal, scenario.weights)
    else:
        from agents.bestcost import objective_field

        h = objective_field(scenario, grid, goal)
    climb_share = scenario.objective.mix_weights()[0]  # the ISAA cost's climb term, as much of it as is priced
    return -_finite(h) / scale, climb_share * scenario.weights[1] * grid.cell[2] / scale, -math.inf


def field_potential(scenario: Scenario) -> Potential:
    """Phi(p, psi) from the ISAA cost-to-go field, in legs (the voxel nearest p, the lattice heading nearest psi)."""
    from uav_env.world.grid import planning_grid

    values = potential_arrays(scenario, "isaa-field")[0]
    grid = planning_grid(scenario)

    def phi(p: np.ndarray, psi: float) -> float:
        i, j, k = grid.to_index(p)
        return float(values[i, j, k, heading_index(psi)])

    return phi


def bestcost_potential(scenario: Scenario) -> Potential:
    """Phi(p, psi) = -(best-cost grid at p's column + k2 * climb to the goal's layer) / (k1 * step_m): ISAA's
    admissible heuristic, with the climb it ignores, as a potential."""
    from uav_env.world.grid import planning_grid

    col, palt, _ = potential_arrays(scenario, "bestcost-field")
    grid = planning_grid(scenario)
    goal = grid.nearest_free(scenario.goal)
    goal_k = int(goal[2]) if goal is not None else int(grid.to_index(scenario.goal)[2])

    def phi(p: np.ndarray, psi: float) -> float:
        i, j, k = grid.to_index(p)
        return float(col[i, j] - palt * max(goal_k - int(k), 0))

    return phi


def path_potential(path: np.ndarray, step_m: float) -> Potential:
    """Phi(p) = -(arc length left after p's projection on the (M, 3) path + distance to it) / step_m."""
    proj = PathProjection(path)

    def phi(p: np.ndarray, psi: float) -> float:
        s, d = proj.project(p)
        return -(proj.arc[-1] - s + d) / step_m

    return phi


def potential_for(scenario: Scenario, kind: str) -> Potential:
    """The potential ``kind`` of a scenario (cached on the scenario)."""
    if kind == "isaa-field":
        return scenario.cached(("potential", kind), lambda: field_potential(scenario))
    if kind == "bestcost-field":
        return scenario.cached(("potential", kind), lambda: bestcost_potential(scenario))
    if kind in _PATH_PLANNERS:
        return scenario.cached(("potential", kind), lambda: _path_potential_of(scenario, kind))
    raise ValueError(f"shaping={kind!r} is not one of {list(KINDS)}")


def _path_potential_of(scenario: Scenario, kind: str) -> Potential:
    from planners import plan

    r = plan(_PATH_PLANNERS[kind], scenario)
    path = r.path if r.success else np.vstack([scenario.start, scenario.goal])
    return path_potential(path, scenario.limits.step_m)


class PotentialShaping(gym.Wrapper):
    """Adds F = gamma * Phi(s') - Phi(s) to each reward (Phi(s') = 0 when s' is terminal)."""

    def __init__(self, env: gym.Env, kind: str, gamma: float = 0.99) -> None:
        super().__init__(env)
        if not 0.0 < gamma <= 1.0:
            raise ValueError(f"gamma={gamma} must lie in (0, 1]")
        if kind not in KINDS:
            raise ValueError(f"shaping={kind!r} is not one of {list(KINDS)}")
        self.kind, self.gamma = kind, gamma
        self._phi: Potential | None = None
        self._last = 0.0

    def _potential(self) -> float:
        assert self._phi is not None
        p, psi = uav_state(self.env)
        return self._phi(p, psi)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._phi = potential_for(self.env.unwrapped.scenario, self.kind)
        self._last = self._potential()
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        phi = 0.0 if terminated else self._potential()
        shaping = self.gamma * phi - self._last
        self._last = phi
        info = dict(info)
        info["reward_terms"] = {**info.get("reward_terms", {}), "shaping": shaping}
        return obs, float(reward) + shaping, terminated, truncated, info


def shaping_wrapper(env: gym.Env, kind: str, gamma: float = 0.99) -> gym.Env:
    """``PotentialShaping(env, kind, gamma)``, for configs that name the shaping by string."""
    if not math.isfinite(gamma):
        raise ValueError(f"gamma={gamma} must be finite")
    return PotentialShaping(env, kind, gamma)


for _kind in FIELD_KINDS:  # the env's planner sensor (field_sensor=...) reads these fields
    register_potential(_kind, lambda s, kind=_kind: potential_arrays(s, kind))
