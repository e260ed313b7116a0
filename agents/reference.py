"""Planners as reference policies: ``PlannerPolicy("isaa" | "astar" | "eaco-csi" | "fluid" | ..., **params)`` with
SB3's ``predict``, for single envs (``reset(env)`` once per episode, as the harness does) and for SB3 vec envs
(``bind(vec_env)``; ``episode_start`` triggers a new plan for that env, as ``evaluate_policy`` passes it).

It plans once per episode on the env's scenario from where the UAV is, then acts:
- discrete env: the move among the nine that the plan takes next (ISAA's plans are exact action sequences;
  other planners' paths are tracked by the allowed move that lands nearest to the path a leg ahead);
- continuous env: pure pursuit of the planned path (the heading and flight-path angle towards the point
  ``lookahead_legs`` legs further along the path, clipped to the UAV's limits).
Planning time is measured apart from the per-step decision time (``last_planning_s``). With ``replan_drift_m``,
it plans again from where the UAV is whenever the drifting weather has moved that far since the last plan (on
the UAV's heading where the planner takes one: its registry entry's ``heading_param``).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np

from planners import PlanResult, plan
from planners.base import planner_spec
from uav_env.envs.world_table import world_of
from uav_env.world.flight import fly_legs
from uav_env.world.grid import PlanningGrid, heading_index
from uav_env.world.move_rule import isaa_move
from uav_env.world.scenario import Scenario
from uav_env.world.wind import UniformWind


class PathProjection:
    """Arc-length queries on an (M, 3) polyline (M >= 2): where a point projects onto it, and points along it."""

    def __init__(self, path: np.ndarray) -> None:
        self.path = np.asarray(path, dtype=float)
        self.a, self.ab = self.path[:-1], np.diff(self.path, axis=0)
        self.seg = np.linalg.norm(self.ab, axis=1)
        self.arc = np.concatenate([[0.0], np.cumsum(self.seg)])
        self._ab2 = np.maximum(np.einsum("ij,ij->i", self.ab, self.ab), 1e-12)

    def project(self, p: np.ndarray) -> tuple[float, float]:
        """(arc length of p's nearest path point, distance to it), metres."""
        t = np.clip(np.einsum("ij,ij->i", p - self.a, self.ab) / self._ab2, 0.0, 1.0)
        d = np.linalg.norm(self.a + t[:, None] * self.ab - p, axis=1)
        k = int(np.argmin(d))
        return float(self.arc[k] + t[k] * self.seg[k]), float(d[k])

    def at(self, s: float) -> np.ndarray:
        """(3,) the path point at arc length s (clamped to the ends)."""
        return np.array([np.interp(s, self.arc, self.path[:, c]) for c in range(3)])


def uav_state(env: gym.Env) -> tuple[np.ndarray, float]:
    """The UAV's position (3,) metres and heading (radians, counter-clockwise from east) read off the env: the
    end of its flown path and its last leg (at the start: the bearing to the goal, on the lattice when discrete)."""
    base = env.unwrapped
    flown = np.asarray(base.path, dtype=float)
    p = flown[-1]
    if len(flown) > 1 and np.hypot(*(flown[-1, :2] - flown[-2, :2])) > 1e-9:
        d = flown[-1] - flown[-2]
        return p, math.atan2(d[1], d[0])
    d = base.scenario.goal - base.scenario.start
    psi = math.atan2(d[1], d[0])
    if isinstance(base.action_space, gym.spaces.Discrete):  # the discrete env starts on the nearest lattice heading
        psi = heading_index(psi) * math.pi / 4
    return p, psi


class _Tracker:
    """One env's plan and how to follow it."""

    def __init__(self, env: gym.Env, result: PlanResult, margin_m: float, t_plan: float = 0.0) -> None:
        self.env = env.unwrapped
        self.step0 = len(self.env.path) - 1  # env steps flown when this plan was made
        self.t_plan = t_plan
        self.scenario: Scenario = self.env.scenario
        self.result = result
        self.path = np.asarray(result.path if result.success else [self.scenario.goal], dtype=float)
        self.waypoints = np.asarray(result.waypoints if result.success else [self.scenario.goal], dtype=float)
        self.projection = PathProjection(self.path) if len(self.path) > 1 else None
        self.margin_m = margin_m
        discrete = isinstance(self.env.action_space, gym.spaces.Discrete)
        self.grid: PlanningGrid | None = world_of(self.scenario, True).grid if discrete else None

        self.planned_on: Scenario = self.scenario  # the scenario the plan was made on (its forecast corrected)
        self.wind_error: np.ndarray | None = None  # the correction of the forecast in it, (2,) m/s
        self.clock: list[float] = [self.env.time_s]  # the env's time at each step since the plan

    def position_heading(self) -> tuple[np.ndarray, float]:
        return uav_state(self.env)

    def wind_error_estimate(self) -> np.ndarray | None:
        """(2,) m/s: the steady wind error the legs flown since the plan show (``PlannerPolicy.replan_wind_mps``),
        None before :data:`WIND_LEGS` legs. Call once per step: it records the env's clock."""
        path = self.env.path
        n = len(path) - 1 - self.step0  # legs flown since the plan
        while len(self.clock) < n + 1:
            self.clock.append(self.env.time_s)
        if n < WIND_LEGS or len(self.clock) != n + 1:
            return None
        pts = np.asarray(path[self.step0 :], dtype=float)
        flown = np.diff(np.asarray(self.clock))
        p, q = pts[:-1], pts[1:]
        length = np.linalg.norm(q - p, axis=1)
        ok = (flown > 0) & (length > 0)
        if ok.sum() < WIND_LEGS:
            return None
        planned = fly_legs(self.planned_on, p[ok], q[ok], self.clock[0]).duration_s
        dv = length[ok] / flown[ok] - length[ok] / planned
        u = (q - p)[ok, :2] / np.linalg.norm((q - p)[ok, :2], axis=1, keepdims=True)
        # a ridge that grows with the noise the legs show (turbulence, gusts: the residual variance of the plain
        # least squares, (m/s)^2): nearly straight tracks cannot tell a cross-track error from that noise, and
        # solving for it anyway divides the noise by their tiny spread (estimates of 10-30 m/s in still forecasts)
        fit = np.linalg.lstsq(u, dv)[0]
        noise = float(np.sum((dv - u @ fit) ** 2)) / (len(u) - 2)  # len(u) >= WIND_LEGS > 2
        ridge = 1e-3 * len(u) + noise / WIND_PRIOR_MPS**2
        return np.linalg.solve(u.T @ u + ridge * np.eye(2), u.T @ dv)

    def target(self, p: np.ndarray, ahead_m: float) -> np.ndarray:
        """The path point ``ahead_m`` metres past the path point nearest to p."""
        if self.projection is None:
            return self.path[0]
        s, _ = self.projection.project(p)
        return self.projection.at(s + ahead_m)

    # -------------------------------------------------------------- actions
    def continuous_action(self) -> np.ndarray:
        lim = self.scenario.limits
        p, psi = self.position_heading()
        q = self.target(p, 2.0 * lim.step_m)
        d = q - p
        dpsi = (math.atan2(d[1], d[0]) - psi + math.pi) % (2 * math.pi) - math.pi
        gamma = math.atan2(d[2], max(math.hypot(d[0], d[1]), 1e-9))
        a0 = np.clip(dpsi / lim.max_turn, -1.0, 1.0)
        a1 = np.clip(gamma / (lim.max_climb if gamma >= 0 else lim.max_dive), -1.0, 1.0)
        return np.array([a0, a1], dtype=np.float32)

    def discrete_action(self) -> int:
        grid = self.grid
        assert grid is not None
        p, psi = self.position_heading()
        here = grid.to_index(p)
        h = heading_index(psi)
        step = len(self.env.path) - 1 - self.step0
        mask = self.env.action_masks()
        # exact: the plan's next node is one of the nine moves
        if step + 1 < len(self.waypoints):
            nxt = grid.to_index(self.waypoints[step + 1])
            for m in range(9):
                _, di, dj, dk = isaa_move(h, m, 1)
                if np.array_equal(here + np.array([di, dj, dk]), nxt) and mask[m]:
                    return m
        # otherwise: the allowed move landing nearest to the path one leg ahead
        q = self.target(p, self.scenario.limits.step_m)
        best, best_d = int(np.argmax(mask)) if mask.any() else 4, math.inf
        for m in np.flatnonzero(mask):
            _, di, dj, dk = isaa_move(h, int(m), 1)
            cand = grid.to_point(here + np.array([di, dj, dk]))
            dist = float(np.linalg.norm(cand - q))
            if dist < best_d:
                best, best_d = int(m), dist
        return best


WIND_LEGS = 6
"""Legs flown since a plan before its wind error is estimated (``PlannerPolicy.replan_wind_mps``)."""
WIND_PRIOR_MPS = 2.0
"""The forecast error (m/s) the wind estimate expects before the legs show one: its ridge is the legs' noise variance
over its square (``_Tracker.wind_error_estimate``)."""


def _uniform(error: np.ndarray) -> UniformWind:
    """The correction ``error`` ((2,) m/s, the way the air moves) as a uniform wind field."""
    speed = float(np.hypot(*error))
    frm = math.degrees(math.atan2(-error[0], -error[1])) % 360.0
    return UniformWind(speed, 0.0 if frm >= 360.0 else frm)


class PlannerPolicy:
    """A planner acting as a policy (see the module docstring).

    Args:
        planner: a registered planner name (``planners.available()``).
        margin_m: extra clearance the continuous env's plan keeps (pure pursuit cuts corners; 0 to plan on
            the scenario as it is). The discrete env replays lattice plans exactly and plans without margin.
        replan_drift_m: when set, plan again from where the UAV is once a weather cell has drifted this many
            metres since the last plan; the new plan sees the drifting cells where they are then, grown by this
            distance (they move that far before the next plan). None plans once per episode.
        replan_off_path_m: when set, plan again from where the UAV is once it is this far (metres) from the plan
            (at most every third step): an expert that corrects any state, as DAgger's labels need.
        replan_wind_mps: when set, plan again from where the UAV is once the wind it meets departs from the one
            it planned on by more than this (m/s): the legs flown since the last plan (at least
            :data:`WIND_LEGS`) give their ground speeds, whose departures from the flight model's on the same
            legs estimate a steady wind error b (least squares of ``dV_g = b . u`` over the legs' tracks u, with a
            ridge of the legs' noise variance over :data:`WIND_PRIOR_MPS` squared: nearly straight legs cannot
            tell a cross-track error from turbulence); the new plan flies the forecast plus b (a ``UniformWind``),
            so a forecast that is off is corrected while zero-mean gusts and turbulence rarely trigger it (tested
            in ``tests/agents/test_replan_in_wind.py``).
        seed: the planner's seed.
        params: the planner's parameters.
    """

    def __init__(
        self,
        planner: str = "isaa",
        margin_m: float = 20.0,
        replan_drift_m: float | None = None,
        replan_off_path_m: float | None = None,
        replan_wind_mps: float | None = None,
        seed: int = 0,
        **params: Any,
    ) -> None:
        if margin_m < 0:
            raise ValueError(f"margin_m={margin_m} must be >= 0")
        if replan_drift_m is not None and not replan_drift_m > 0:
            raise ValueError(f"replan_drift_m={replan_drift_m} must be > 0 (or None: plan once per episode)")
        if replan_off_path_m is not None and not replan_off_path_m > 0:
            raise ValueError(f"replan_off_path_m={replan_off_path_m} must be > 0 (or None: never)")
        self.planner, self.margin_m, self.seed, self.params = planner, margin_m, seed, params
        if replan_wind_mps is not None and not replan_wind_mps > 0:
            raise ValueError(f"replan_wind_mps={replan_wind_mps} must be > 0 (or None: never)")
        self.replan_drift_m, self.replan_off_path_m = replan_drift_m, replan_off_path_m
        self.replan_wind_mps = replan_wind_mps
        self.replans = 0
        self._trackers: list[_Tracker | None] = [None]
        self._vec_env: Any = None
        self.last_planning_s = 0.0

    def __repr__(self) -> str:
        return f"PlannerPolicy({self.planner!r})"

    def _plan_for(self, env: gym.Env, now: bool = False, wind_error: np.ndarray | None = None) -> _Tracker:
        """Plan for the env's scenario from its start; with ``replan_drift_m`` (or ``now``), from where the UAV is,
        with the drifting weather cells where they are at the current time, grown by ``replan_drift_m``, and the
        forecast corrected by ``wind_error`` ((2,) m/s east, north; see ``replan_wind_mps``)."""
        base = env.unwrapped
        scenario: Scenario = base.scenario
        if wind_error is not None and np.hypot(*wind_error) > 0:
            scenario = scenario.replace(fields=(*scenario.fields, _uniform(wind_error)))
        discrete = isinstance(base.action_space, gym.spaces.Discrete)
        params = dict(self.params)
        t = 0.0
        target = scenario
        if now or (self.replan_drift_m is not None and any(c.velocity != (0.0, 0.0) for c in scenario.weather)):
            p, psi = uav_state(env)
            t = base.time_s
            target = None
            for grow in (self.replan_drift_m or 0.0, 0.0):  # cells move that far before the next plan: keep clear
                cells = tuple(
                    replace(
                        c,
                        center=tuple(float(v) for v in c.center_at(t)),
                        core_radius=c.core_radius + grow,
                        influence_radius=c.influence_radius + grow,
                    )
                    if c.velocity != (0.0, 0.0)
                    else c
                    for c in scenario.weather
                )
                try:
                    target = scenario.replace(start=tuple(p), weather=cells)
                    break
                except ValueError:  # the UAV is inside a grown (or even the true) core now
                    continue
            if target is None:
                if not now:
                    target = scenario
                else:
                    return self._trackers_for(env)
            heading = planner_spec(self.planner).heading_param  # the planner's start heading, where it takes one
            if heading is not None:
                params.setdefault(heading, math.degrees(psi))
        candidates = [target]
        if not discrete and self.margin_m > 0:  # plan with the margin first (it may make the start infeasible)
            try:
                lim = {"min_clearance_m": scenario.limits.min_clearance_m + self.margin_m}
                candidates.insert(0, target.replace(limits=lim))
            except ValueError:
                pass
        t0 = time.perf_counter()
        for cand in candidates:
            result = plan(self.planner, cand, seed=self.seed, **params)
            if cand is not base.scenario:  # a copy planned on once: free its grids and search arrays (GBs on 30 km)
                cand.clear_cache()
            if result.success:
                break
        self.last_planning_s = time.perf_counter() - t0
        if now and not result.success:  # a failed replan keeps the plan it had
            return self._trackers_for(env)
        tracker = _Tracker(env, result, self.margin_m, t_plan=t)
        tracker.planned_on, tracker.wind_error = scenario, wind_error
        return tracker

    def _trackers_for(self, env: gym.Env) -> _Tracker:
        for tr in self._trackers:
            if tr is not None and tr.env is env.unwrapped:
                return tr
        raise RuntimeError("PlannerPolicy: no plan for this env")

    def _maybe_replan(self, env: gym.Env, tracker: _Tracker) -> _Tracker:
        """A new plan from here when a weather cell has drifted ``replan_drift_m`` since ``tracker``'s plan, or
        when the UAV is ``replan_off_path_m`` off it."""
        scenario = tracker.scenario
        if self.replan_off_path_m is not None and tracker.projection is not None:
            path = tracker.env.path
            if len(path) - 1 - tracker.step0 >= 3:
                _, off = tracker.projection.project(np.asarray(path[-1], dtype=float))
                if off > self.replan_off_path_m:
                    self.replans += 1
                    return self._plan_for(tracker.env, now=True)
        if self.replan_wind_mps is not None:
            error = tracker.wind_error_estimate()
            if error is not None and np.hypot(*error) > self.replan_wind_mps:
                self.replans += 1
                total = error if tracker.wind_error is None else tracker.wind_error + error
                return self._plan_for(tracker.env, now=True, wind_error=total)
        if self.replan_drift_m is None or not scenario.weather:
            return tracker
        t = tracker.env.time_s
        speed = max(math.hypot(*c.velocity) for c in scenario.weather)
        if speed * (t - tracker.t_plan) < self.replan_drift_m:
            return tracker
        self.replans += 1
        return self._plan_for(env, now=True)

    def reset(self, env: gym.Env) -> float:
        """Plan for a new episode of a single env (already reset); returns the planning seconds."""
        self._vec_env = None
        self._trackers = [self._plan_for(env)]
        return self.last_planning_s

    def bind(self, vec_env: Any) -> PlannerPolicy:
        """Follow the envs of an SB3 DummyVecEnv (planning at each ``episode_start``)."""
        self._vec_env = vec_env
        self._trackers = [None] * vec_env.num_envs
        return self

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """The next action(s), SB3-style: one action for a single env, a batch for a bound vec env."""
        if self._vec_env is None:
            tracker = self._trackers[0]
            if tracker is None:
                raise RuntimeError("PlannerPolicy: call reset(env) after env.reset(), or bind(vec_env), first")
            tracker = self._trackers[0] = self._maybe_replan(tracker.env, tracker)
            return np.asarray(self._act(tracker)), state
        actions = []
        for k in range(self._vec_env.num_envs):
            env = self._vec_env.envs[k]
            if self._trackers[k] is None or (episode_start is not None and episode_start[k]):
                self._trackers[k] = self._plan_for(env)
            else:
                self._trackers[k] = self._maybe_replan(env, self._trackers[k])  # type: ignore[arg-type]
            actions.append(self._act(self._trackers[k]))  # type: ignore[arg-type]
        return np.asarray(actions), state

    @staticmethod
    def _act(tracker: _Tracker) -> Any:
        if isinstance(tracker.env.action_space, gym.spaces.Discrete):
            return tracker.discrete_action()
        return tracker.continuous_action()
