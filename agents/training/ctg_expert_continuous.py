"""An exact-field expert for the continuous env: from the UAV's state (position, heading, time), the action of a
9 x 9 grid over [-1, 1]^2 (heading change x flight-path angle) that minimises the leg's cost plus ISAA's cost-to-go
where it lands, among the actions the env's safety shield accepts (the leg feasible in the wind met now and an
escape after it: the shield's own check, ``uav_env.envs._shield_kernel._safe``).

The cost-to-go is ISAA's field (one backward Dijkstra per scenario, under the scenario's objective and its forecast
wind, cached on the scenario: ``planners.search.cost_to_go.scenario_cost_to_go``), read between its lattice states
by :func:`field_value`. The leg's cost is the world model's (``uav_env.world.metrics.move_cost``, the forecast wind,
as the field prices its moves). So every state the learner visits has a label without replanning: DAgger's expert
for ``UAVTerrain-v0`` (``uav-train --bc isaa --bc-expert cost-to-go``). A leg that reaches the goal costs only
itself. The shield's check and the gust the wind sensor reads are the env's compiled kernels, called as its step
calls them. When no grid action is accepted, the one of least leg cost + field is flown if its leg can be flown in
the forecast at all (finite cost), else straight and level; the leg may then hit what the shield saw coming.
"""

from __future__ import annotations

import math
import time
from typing import Any

import gymnasium as gym
import numpy as np

from planners.search.cost_to_go import CostToGo, scenario_cost_to_go
from uav_env.envs import _env_kernels as K
from uav_env.envs._shield_kernel import _at_goal as at_goal_rule
from uav_env.envs._shield_kernel import _safe as safe_action
from uav_env.envs._step_kernels import _episode_gust as episode_gust
from uav_env.world.metrics import move_cost

GRID = np.linspace(-1.0, 1.0, 9)
ACTIONS = np.array([(a0, a1) for a0 in GRID for a1 in GRID])  # (81, 2): heading change, flight-path angle


def field_value(field: CostToGo, points: np.ndarray, heading_rad: np.ndarray) -> np.ndarray:
    """(N,) ISAA cost-to-go at (N, 3) points (metres) and headings (rad, counter-clockwise from east): trilinear
    between the 8 voxels around each point and linear between the two lattice headings around its heading, over the
    finite corners only (their weights renormalised); inf where no corner is finite (outside the grid, in the
    terrain, or cut off from the goal)."""
    if field.values.ndim != 4:
        raise ValueError(f"field_value reads an 'isaa' field (nx, ny, nz, 8); got planner={field.planner!r}")
    values, grid = field.values, field.grid
    p = np.atleast_2d(np.asarray(points, dtype=float))
    f = (p - np.asarray(grid.origin)) / np.asarray(grid.cell)
    i0 = np.floor(f).astype(np.int64)
    w = f - i0
    hf = np.mod(np.asarray(heading_rad, dtype=float) / (math.pi / 4.0), 8.0)
    h0 = np.floor(hf).astype(np.int64) % 8
    wh = hf - np.floor(hf)
    shape = np.array(values.shape[:3])
    total = np.zeros(len(p))
    weight = np.zeros(len(p))
    for corner in range(8):
        off = np.array([(corner >> 0) & 1, (corner >> 1) & 1, (corner >> 2) & 1])
        idx = i0 + off
        cw = np.prod(np.where(off == 1, w, 1.0 - w), axis=1)
        inside = np.all((idx >= 0) & (idx < shape), axis=1)
        c = np.clip(idx, 0, shape - 1)
        for h, hw in ((h0, 1.0 - wh), ((h0 + 1) % 8, wh)):
            v = values[c[:, 0], c[:, 1], c[:, 2], h]
            ok = inside & np.isfinite(v) & (cw * hw > 0.0)
            total += np.where(ok, cw * hw * np.where(ok, v, 0.0), 0.0)
            weight += np.where(ok, cw * hw, 0.0)
    out = np.full(len(p), np.inf)
    has = weight > 0.0
    out[has] = total[has] / weight[has]
    return out


class ContinuousCostToGoExpert:
    """SB3-style ``predict`` for ``UAVTerrain-v0`` (``reset(env)`` once per episode, as the harness and
    ``agents.training.demos.collect`` call it). ``shield_legs`` is the look-ahead of the escape check (as the env's
    ``shield_legs``); ``last_planning_s`` the seconds the field took (0 when cached)."""

    def __init__(self, shield_legs: int = 3) -> None:
        if not (isinstance(shield_legs, int) and shield_legs >= 1):
            raise ValueError(f"shield_legs={shield_legs!r} must be an integer >= 1")
        self.shield_legs = shield_legs
        self.env: gym.Env | None = None
        self.field: CostToGo | None = None
        self.last_planning_s = 0.0

    def reset(self, env: gym.Env) -> float:
        base = env.unwrapped
        if isinstance(base.action_space, gym.spaces.Discrete):
            raise ValueError("ContinuousCostToGoExpert flies the continuous env; use CostToGoExpert for the discrete")
        t0 = time.perf_counter()
        self.env, self.field = env, scenario_cost_to_go(base.scenario, "isaa")
        self.last_planning_s = time.perf_counter() - t0
        return self.last_planning_s

    def action(self) -> np.ndarray:
        """The expert's action (2,) in [-1, 1]^2 from the env's current state."""
        if self.env is None or self.field is None:
            raise RuntimeError("call reset(env) before predict")
        base = self.env.unwrapped
        fpar, ipar, heights, objs = base._table.tables[:4]
        cfg, wst = base._cfg, base._state.wst
        fst = base._state.fst[0]
        px, py, pz, psi, t = (float(fst[i]) for i in (K.FS_X, K.FS_Y, K.FS_Z, K.FS_PSI, K.FS_T))
        w = int(base._state.ist[0, K.IS_WORLD])
        ends = np.array([K.leg_end(fpar, w, px, py, pz, psi, a0, a1) for a0, a1 in ACTIONS])  # (81, 5)
        q, heading = ends[:, :3], ends[:, 3]
        p = np.broadcast_to(np.array([px, py, pz]), q.shape)
        cost = np.asarray(move_cost(base.scenario, p, q, t), dtype=float)
        at_goal = np.array([at_goal_rule(fpar, w, *qi) for qi in q])  # the env's rule: within one leg
        total = cost + np.where(at_goal, 0.0, field_value(self.field, q, heading))
        gx, gy, gz = episode_gust(fpar, ipar, heights, cfg, wst, 0, w, px, py, pz, psi, t)
        order = np.argsort(np.where(np.isfinite(total), total, np.inf), kind="stable")
        for a in order:
            if not np.isfinite(total[a]):
                break
            a0, a1 = ACTIONS[a]
            if safe_action(fpar, ipar, heights, objs, w, px, py, pz, psi, t, a0, a1, self.shield_legs, gx, gy, gz):
                return ACTIONS[a].copy()
        cheapest = order[0]
        return ACTIONS[cheapest].copy() if np.isfinite(cost[cheapest]) else np.array([0.0, 0.0])

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        return self.action().astype(np.float32), state
