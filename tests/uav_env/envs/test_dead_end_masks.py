"""The discrete env's dead-end masks (dead_end_masks=True with field_sensor="isaa-field"): a move is allowed when the
planning grid allows it and ISAA's cost-to-go from its landing state is finite; the single and the vector env agree;
bad combinations are named."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import agents  # noqa: F401  (registers the planner fields)
import uav_env  # noqa: F401
from agents.shaping import potential_arrays
from planners.search.cost_to_go import scenario_cost_to_go
from uav_env.envs import _env_kernels as K
from uav_env.envs import _step_kernels as S
from uav_env.envs.vector import UAVTerrainDiscreteVectorEnv
from uav_env.envs.world_table import State, WorldTable, with_potential, world_of
from uav_env.world.move_rule import isaa_move
from uav_env.world.presets import load_scenario


def test_dead_end_masks_remove_exactly_the_moves_into_infinite_cost_to_go() -> None:
    s = load_scenario("eaco-complex")
    ctg = scenario_cost_to_go(s, "isaa").values
    values, palt, dead = potential_arrays(s, "isaa-field")
    assert np.isinf(ctg).any() and np.isfinite(dead)
    assert (values[np.isinf(ctg)] < dead).all() and (values[np.isfinite(ctg)] > dead).all()
    world = with_potential(world_of(s, discrete=True), values, palt, dead)
    table = WorldTable([world])
    grid = world.grid
    assert grid is not None
    rng = np.random.default_rng(7)
    free = np.argwhere(grid.free)
    n = 3000
    ist = np.zeros((n, K.N_IST), dtype=np.int64)
    ist[:, :3] = free[rng.integers(0, len(free), n)]
    ist[:, 3] = rng.integers(0, 8, n)
    st = State(np.zeros((n, K.N_FST)), ist)
    plain, masked = np.zeros((n, 9), dtype=np.bool_), np.zeros((n, 9), dtype=np.bool_)
    cfg = np.zeros(K.N_CFG)
    S.masks(table.tables, cfg, st, plain)
    cfg[K.C_DEAD] = 1.0
    S.masks(table.tables, cfg, st, masked)
    want = plain.copy()
    for e in range(n):
        i, j, k, h = ist[e, :4]
        for m in np.flatnonzero(plain[e]):
            nh, di, dj, dk = isaa_move(int(h), int(m), 1)
            want[e, m] = np.isfinite(ctg[i + di, j + dj, k + dk, nh])
    np.testing.assert_array_equal(masked, want)
    assert (plain & ~masked).any()  # some allowed moves lead into dead ends, and are masked


def test_single_and_vector_env_masks_agree_and_bad_options_are_named() -> None:
    kw = {"scenario": "eaco-complex", "field_sensor": "isaa-field", "dead_end_masks": True}
    env = gym.make("UAVTerrainDiscrete-v0", max_steps=40, **kw)
    venv = UAVTerrainDiscreteVectorEnv(num_envs=1, max_episode_steps=40, **kw)
    env.reset(seed=3)
    venv.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(40):
        m = env.unwrapped.action_masks()
        np.testing.assert_array_equal(m, venv.action_masks()[0])
        a = int(rng.choice(np.flatnonzero(m))) if m.any() else 0
        _, _, te, tr, _ = env.step(a)
        venv.step(np.array([a]))
        if te or tr:
            break
    with pytest.raises(ValueError, match="dead_end_masks=True needs a field_sensor"):
        gym.make("UAVTerrainDiscrete-v0", scenario="eaco-complex", dead_end_masks=True)
    with pytest.raises(ValueError, match="dead_end_masks=True is for UAVTerrainDiscrete-v0"):
        gym.make("UAVTerrain-v0", scenario="eaco-complex", field_sensor="isaa-field", dead_end_masks=True)
    with pytest.raises(ValueError, match="'bestcost-field' does not know its dead ends; use field_sensor='isaa-field'"):
        gym.make("UAVTerrainDiscrete-v0", scenario="eaco-complex", field_sensor="bestcost-field", dead_end_masks=True)
    with pytest.raises(ValueError, match="dead_end_masks=1 must be True or False"):
        gym.make("UAVTerrainDiscrete-v0", scenario="eaco-complex", field_sensor="isaa-field", dead_end_masks=1)


def test_dead_below_is_checked() -> None:
    world = world_of(load_scenario("eaco-simple"), discrete=True)
    grid = world.grid
    assert grid is not None
    assert world.fpar[K.F_PDEAD] == -np.inf  # a world without a potential knows no dead ends
    with pytest.raises(ValueError, match="dead_below=nan must be a number < inf"):
        with_potential(world, np.zeros((*grid.shape, 8)), 0.0, float("nan"))
    with pytest.raises(ValueError, match="dead_below needs a per-state potential"):
        with_potential(world, np.zeros(grid.shape[:2]), 0.0, -1.0)


def test_a_goal_ringed_by_no_fly_zones_ends_the_episode_saying_no_move_is_left() -> None:
    """Every dead-end mask False would fly move 0: the step ends the episode there instead (truncated, nothing
    flown, ``info["no_move_left"]``), in the single and the vector env alike."""
    import math

    from uav_env.world.obstacles import NoFlyZone

    s = load_scenario("eaco-simple")
    gx, gy = 6000.0, 6000.0
    angles = np.linspace(0, 2 * math.pi, 24, endpoint=False)
    ring = tuple(NoFlyZone((gx + 1500 * math.cos(a), gy + 1500 * math.sin(a)), 300.0) for a in angles)
    goal = s.goal.copy()
    goal[:2] = (gx, gy)
    goal[2] = s.terrain.height_at(gx, gy) + 100.0
    ringed = s.replace(no_fly=ring, goal=goal, name="ringed")
    kw = {"scenario": ringed, "field_sensor": "isaa-field", "dead_end_masks": True}
    env = gym.make("UAVTerrainDiscrete-v0", **kw)
    obs0, _ = env.reset(seed=0)
    assert not env.unwrapped.action_masks().any()
    obs, reward, terminated, truncated, info = env.step(0)
    assert (terminated, truncated, reward) == (False, True, 0.0)
    assert info["no_move_left"] is True and info["collision"] == "" and not info["is_success"]
    assert info["step"] == 0 and info["time_s"] == 0.0 and np.array_equal(obs, obs0)
    assert "path_metrics" not in info  # nothing was flown
    venv = UAVTerrainDiscreteVectorEnv(num_envs=2, **kw)
    vobs0, _ = venv.reset(seed=0)
    assert not venv.action_masks().any()
    vobs, rewards, terms, truncs, infos = venv.step(np.zeros(2, dtype=np.int64))
    assert truncs.all() and not terms.any() and (rewards == 0.0).all() and np.array_equal(vobs, vobs0)
    assert infos["no_move_left"].all() and infos["_no_move_left"].all() and (infos["step"] == 0).all()
    np.testing.assert_array_equal(vobs[0], obs)  # env 0 = the single env seeded 0
    assert (infos["collision_code"] == 0).all() and "path_metrics" not in infos
    plain = gym.make("UAVTerrainDiscrete-v0", scenario=ringed)
    plain.reset(seed=0)
    assert plain.unwrapped.action_masks().any()  # without dead-end masks the moves are there (into the ring)
    assert "no_move_left" not in plain.step(int(np.argmax(plain.unwrapped.action_masks())))[4]


def test_a_reachable_goal_never_says_no_move_is_left() -> None:
    kw = {"scenario": "eaco-simple", "field_sensor": "isaa-field", "dead_end_masks": True}
    venv = UAVTerrainDiscreteVectorEnv(num_envs=4, **kw)
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(40):
        masks = venv.action_masks()
        assert masks.any(axis=1).all()
        actions = np.array([rng.choice(np.flatnonzero(m)) for m in masks])
        infos = venv.step(actions)[4]
        assert "no_move_left" not in infos
