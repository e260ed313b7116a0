"""The evaluation harness: one code path runs any policy (an SB3 model, a ``PlannerPolicy``, ``RandomPolicy``)
over a suite of scenarios in the env and returns one ``EpisodeRecord`` per episode, with the flown path's
``path_metrics``, the cost ratio to ISAA's plan on the same scenario, per-step decision time and planning time.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

import uav_env  # noqa: F401  (registers the env ids)
from agents.benchmark.records import EpisodeRecord
from agents.benchmark.suites import SuiteEntry


class Policy(Protocol):
    """What the harness drives: SB3's ``predict`` signature."""

    def predict(
        self, observation: np.ndarray, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[np.ndarray, Any]: ...


class RandomPolicy:
    """Uniform random actions from the env's action space (masked moves only, in the discrete env), drawn from
    its own seeded generator: the score's zero."""

    def __init__(self, seed: int = 0) -> None:
        self.rng = np.random.default_rng(seed)
        self.env: gym.Env | None = None

    def reset(self, env: gym.Env) -> float:
        self.env = env
        return 0.0

    def predict(
        self, observation: np.ndarray, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[np.ndarray, Any]:
        if self.env is None:
            raise RuntimeError("RandomPolicy.reset(env) must be called before predict()")
        space = self.env.action_space
        if isinstance(space, gym.spaces.Discrete):
            mask = self.env.unwrapped.action_masks()
            choices = np.flatnonzero(mask) if mask.any() else np.arange(space.n)
            return np.asarray(self.rng.choice(choices)), None
        return self.rng.uniform(space.low, space.high).astype(space.dtype), None


def predict_action(policy: Policy, obs: np.ndarray, env: gym.Env) -> Any:
    """``policy``'s deterministic action for ``obs`` in ``env`` (MaskablePPO gets the env's action masks)."""
    if type(policy).__name__ == "MaskablePPO":
        action, _ = policy.predict(obs, deterministic=True, action_masks=env.unwrapped.action_masks())  # type: ignore[call-arg]
    else:
        action, _ = policy.predict(obs, deterministic=True)
    return action


def has_planner_sensor(env: gym.Env) -> bool:
    """Whether ``env`` observes a planner's field (``field_sensor``), whose computation is then planning time."""
    return getattr(getattr(env.unwrapped, "config", None), "field_sensor", None) is not None


def run_episode(
    policy: Policy, env: gym.Env, seed: int, max_steps: int | None = None
) -> tuple[dict[str, Any], list[float], float, float]:
    """One episode: (final info, rewards, mean decision seconds, planning seconds). Planning is the planner's
    own, and, for an env with a planner sensor (``field_sensor``), the reset that computes the sensor's field.
    The final info also holds ``"flight"``: the summed duration (s) and energy (J) of the legs flown
    (``info["leg"]``, the flight model's in the wind met)."""
    t0 = time.perf_counter()
    obs, info = env.reset(seed=seed)
    planning = time.perf_counter() - t0 if has_planner_sensor(env) else 0.0
    planning += policy.reset(env) if hasattr(policy, "reset") else 0.0  # planners plan here
    rewards: list[float] = []
    decide = duration = energy = 0.0
    limit = max_steps or 10**9
    done = False
    while not done and len(rewards) < limit:
        t0 = time.perf_counter()
        action = predict_action(policy, obs, env)
        decide += time.perf_counter() - t0
        if isinstance(env.action_space, gym.spaces.Discrete):
            action = int(np.asarray(action).reshape(()))
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(float(reward))
        leg = info.get("leg", {})
        duration += float(leg.get("duration_s", math.nan))
        energy += float(leg.get("energy_j", math.nan))
        done = terminated or truncated
    info = {**info, "flight": {"duration_s": duration, "energy_j": energy}}  # the legs flown, in the wind met
    return info, rewards, decide / max(1, len(rewards)), float(planning)


def isaa_costs(entries: Sequence[SuiteEntry]) -> dict[str, float]:
    """ISAA's plan cost per scenario id (the reference of ``cost_ratio_isaa``; inf where it fails)."""
    from planners import plan

    out = {}
    for e in entries:
        r = plan("isaa", e.scenario)
        out[e.id] = r.cost if r.success else math.inf
    return out


def evaluate_policy_on_suite(
    policy: Policy,
    name: str,
    entries: Iterable[SuiteEntry],
    env_id: str,
    env_kwargs: dict[str, Any] | None = None,
    reference_costs: dict[str, float] | None = None,
    seed: int = 0,
    on_record: Callable[[EpisodeRecord], None] | None = None,
    paths: dict[tuple[str, str], np.ndarray] | None = None,
) -> list[EpisodeRecord]:
    """Run ``policy`` (recorded as ``name``) once on each scenario in env ``env_id``; ``reference_costs`` maps a
    scenario id to ISAA's cost for the cost ratio (NaN when absent). ``on_record`` is called with each record as
    it is made; ``paths``, when given, receives the flown (N, 3) path under (name, scenario id)."""
    records = []
    for k, entry in enumerate(entries):
        t0 = time.perf_counter()
        env = gym.make(env_id, scenario=entry.scenario, **(env_kwargs or {}))
        made_s = time.perf_counter() - t0  # a planner sensor's field is computed here (or at the first reset)
        try:
            info, rewards, decide, planning = run_episode(policy, env, seed + k)
            planning += made_s if has_planner_sensor(env) else 0.0
            if paths is not None:
                paths[(name, entry.id)] = np.asarray(env.unwrapped.path, dtype=float)
        finally:
            env.close()
        pm = info.get("path_metrics")
        pm = dict(pm) if pm is not None else {}
        success = bool(info.get("is_success", False))
        ref = (reference_costs or {}).get(entry.id, math.nan)
        cost = float(pm.get("cost", math.nan))
        ratio = cost / ref if success and math.isfinite(ref) and ref > 0 else math.nan
        rec = EpisodeRecord(
            policy=name,
            scenario=entry.id,
            success=success,
            collision=str(info.get("collision", "")),
            episode_return=float(np.sum(rewards)),
            cost=cost,
            cost_ratio_isaa=ratio,
            length_m=float(pm.get("length_m", math.nan)),
            max_climb_deg=float(pm.get("max_climb_deg", math.nan)),
            threat_exposure=float(pm.get("threat_exposure", math.nan)),
            min_clearance_m=float(pm.get("min_clearance_m", math.nan)),
            steps=len(rewards),
            decision_s=decide,
            planning_s=planning,
            duration_s=info["flight"]["duration_s"],
            energy_j=info["flight"]["energy_j"],
        )
        records.append(rec)
        if on_record is not None:
            on_record(rec)
    return records
