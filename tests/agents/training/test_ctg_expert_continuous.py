"""The continuous env's cost-to-go expert (agents.training.ctg_expert_continuous): the field read between lattice
states, the action it picks (the cheapest leg cost + field among the shield's accepted actions), that it flies to
the goal through wind, gusts and turbulence, deterministically, and that DAgger takes it when asked."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import uav_env  # noqa: F401
from agents.benchmark.suites import suite
from agents.reference import PlannerPolicy
from agents.training.ctg_expert_continuous import ACTIONS, ContinuousCostToGoExpert, field_value
from planners.search.cost_to_go import scenario_cost_to_go
from uav_env.envs import _env_kernels as K
from uav_env.world.metrics import move_cost

WEATHER = {"turbulence": "moderate", "gusts": {"rate_per_min": 2.0}}


@pytest.fixture(scope="module")
def windy():
    return suite("wind", n=2)


@pytest.fixture(scope="module")
def field(windy):
    return scenario_cost_to_go(windy[0].scenario, "isaa")


def test_the_field_is_read_exactly_at_lattice_states_and_linearly_between(field) -> None:
    grid, values = field.grid, field.values
    idx = np.argwhere(np.isfinite(values[..., 0]) & np.isfinite(values[..., 1]))[::997][:40]
    pts = grid.to_point(idx[:, :3])
    np.testing.assert_allclose(field_value(field, pts, np.zeros(len(pts))), values[idx[:, 0], idx[:, 1], idx[:, 2], 0])
    # halfway between the two lattice headings east (0) and north-east (1): their mean
    mid = field_value(field, pts, np.full(len(pts), math.pi / 8))
    want = (values[idx[:, 0], idx[:, 1], idx[:, 2], 0] + values[idx[:, 0], idx[:, 1], idx[:, 2], 1]) / 2
    np.testing.assert_allclose(mid, want)
    # halfway between two finite neighbours along x: their mean; heading pi is lattice heading 4
    both = np.argwhere(np.isfinite(values[:-1, :, :, 4]) & np.isfinite(values[1:, :, :, 4]))[::991][:40]
    a = grid.to_point(both)
    half = a + np.array([grid.cell[0] / 2, 0.0, 0.0])
    want = (values[both[:, 0], both[:, 1], both[:, 2], 4] + values[both[:, 0] + 1, both[:, 1], both[:, 2], 4]) / 2
    np.testing.assert_allclose(field_value(field, half, np.full(len(a), math.pi)), want)


def test_the_field_is_infinite_outside_and_ignores_infinite_corners(field) -> None:
    grid, values = field.grid, field.values
    far = np.asarray(grid.origin) - 10 * np.asarray(grid.cell)
    assert field_value(field, far[None], np.zeros(1))[0] == math.inf
    # a free voxel beside one cut off (inf): halfway between them reads the free one's value
    pairs = np.argwhere(np.isfinite(values[:-1, :, :, 0]) & ~np.isfinite(values[1:, :, :, 0]))
    assert len(pairs)
    i, j, k = pairs[0]
    half = grid.to_point(np.array([i, j, k])) + np.array([grid.cell[0] / 2, 0.0, 0.0])
    assert field_value(field, half[None], np.zeros(1))[0] == pytest.approx(values[i, j, k, 0])
    with pytest.raises(ValueError, match="reads an 'isaa' field"):
        field_value(scenario_cost_to_go(suite("test", n=1)[0].scenario, "astar"), half[None], np.zeros(1))


def _fly(env, policy, seed):
    obs, _ = env.reset(seed=seed)
    policy.reset(env)
    done, info, actions = False, {}, []
    while not done:
        a, _ = policy.predict(obs)
        actions.append(a)
        obs, _, term, trunc, info = env.step(a)
        done = term or trunc
    return info, np.array(actions), env.unwrapped.path


def test_the_expert_flies_through_wind_and_gusts_to_the_goal_the_same_each_time(windy) -> None:
    for e in windy:
        runs = [
            _fly(gym.make("UAVTerrain-v0", scenario=e.scenario, **WEATHER), ContinuousCostToGoExpert(), 5)
            for _ in range(2)
        ]
        (info, actions, path), (_, actions2, path2) = runs
        assert info["is_success"], (e.id, info["collision"])
        np.testing.assert_array_equal(actions, actions2)
        np.testing.assert_array_equal(path, path2)
        assert set(map(tuple, actions)) <= set(map(tuple, ACTIONS.astype(np.float32)))


def test_the_action_is_the_cheapest_accepted_leg_plus_field(windy) -> None:
    e = windy[1]
    env = gym.make("UAVTerrain-v0", scenario=e.scenario)  # no gusts: the accepted set is the feasible one here
    env.reset(seed=0)
    ex = ContinuousCostToGoExpert()
    ex.reset(env)
    base = env.unwrapped
    fpar = base._table.tables[0]
    fst = base._state.fst[0]
    p = fst[:3].copy()
    ends = np.array([K.leg_end(fpar, 0, *p, fst[K.FS_PSI], a0, a1) for a0, a1 in ACTIONS])
    total = move_cost(base.scenario, np.broadcast_to(p, ends[:, :3].shape), ends[:, :3], 0.0) + field_value(
        ex.field, ends[:, :3], ends[:, 3]
    )
    chosen = ex.action()
    best = ACTIONS[int(np.argmin(total))]
    np.testing.assert_array_equal(chosen, best)  # the start's best leg is accepted (open air above the start)


def test_the_expert_refuses_the_discrete_env_and_needs_a_reset() -> None:
    with pytest.raises(RuntimeError, match="call reset"):
        ContinuousCostToGoExpert().action()
    env = gym.make("UAVTerrainDiscrete-v0", scenario="eaco-simple")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="flies the continuous env"):
        ContinuousCostToGoExpert().reset(env)
    with pytest.raises(ValueError, match="shield_legs=0 must be an integer >= 1"):
        ContinuousCostToGoExpert(shield_legs=0)


@pytest.mark.parametrize(
    ("expert", "kind"), [(None, PlannerPolicy), ("plan", PlannerPolicy), ("cost-to-go", ContinuousCostToGoExpert)]
)
def test_dagger_in_the_continuous_env_takes_the_expert_asked_for(monkeypatch, expert, kind) -> None:
    import agents.training.bc as bc
    from agents.training.build import build_model, build_vec_env
    from agents.training.config import TrainConfig

    seen = []
    monkeypatch.setattr(bc, "dagger", lambda model, labeller, *a, **k: (seen.append((labeller, k)), (None, []))[1])
    hyper = {"n_envs": 1, "n_steps": 64, "batch_size": 64}
    cfg = TrainConfig(
        algo="ppo",
        env_id="UAVTerrain-v0",
        timesteps=64,
        env_kwargs={"scenario": "eaco-simple"},
        hyperparams=hyper,
        vec="dummy",
        bc="isaa",
        bc_expert=expert,
    )
    model = build_model(cfg, build_vec_env(cfg))
    bc.pretrain_from_planner(model, lambda: None, "isaa", 1, 1, 0, 0.99, expert=cfg.bc_expert, epochs=3)
    assert isinstance(seen[0][0], kind) and seen[0][1]["epochs"] == 3
    with pytest.raises(ValueError, match="needs a planner with an exact cost-to-go field"):
        bc.pretrain_from_planner(model, lambda: None, "eaco-csi", 1, 1, 0, 0.99, expert="cost-to-go")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"bc": "isaa", "bc_expert": "oracle"}, r"bc_expert='oracle' is not one of \[None, 'plan', 'cost-to-go'\]"),
        ({"bc_expert": "plan"}, r"bc_expert='plan' needs bc"),
        ({"bc": "eaco-csi", "bc_expert": "cost-to-go"}, r"needs a planner with an exact cost-to-go field"),
        ({"bc": "isaa", "bc_epochs": 0}, r"bc_epochs=0 must be an integer >= 1"),
    ],
)
def test_a_bad_bc_expert_or_epochs_is_named(kwargs, match) -> None:
    from agents.training.config import TrainConfig

    with pytest.raises(ValueError, match=match):
        TrainConfig(algo="ppo", env_id="UAVTerrain-v0", timesteps=64, **kwargs)


def test_dagger_episodes_cycle_over_scenarios_drawn_once() -> None:
    """With ``scenarios`` each episode flies its scenario object (so the expert's field is computed once a scenario),
    and ``draw_scenarios`` gives the env's own draws, the same for the same seed."""
    from agents.training.bc import draw_scenarios
    from agents.training.demos import collect

    kw = {"dem": "jacksboro", "generator": {"wind": {"speed_mps": (5.0, 10.0)}, "objective": "time"}, **WEATHER}

    def make_env():
        return gym.make("UAVTerrain-v0", max_steps=40, **kw)

    drawn = draw_scenarios(make_env, 2, seed=7)
    again = draw_scenarios(make_env, 2, seed=7)
    assert [s.summary() for s in drawn] == [s.summary() for s in again]
    assert drawn[0].summary() != drawn[1].summary()
    flown = []

    class Recording(ContinuousCostToGoExpert):
        def reset(self, env):
            flown.append(env.unwrapped.scenario)
            return super().reset(env)

    expert = Recording()
    collect(expert, make_env, 4, seed=0, scenarios=drawn)
    assert [id(s) for s in flown] == [id(drawn[0]), id(drawn[1]), id(drawn[0]), id(drawn[1])]
    assert expert.last_planning_s < 0.05  # the fourth episode's field was cached on its scenario
    with pytest.raises(ValueError, match="n=0 must be an integer >= 1"):
        draw_scenarios(make_env, 0, seed=0)
    from agents.training.config import TrainConfig

    with pytest.raises(ValueError, match=r"bc_scenarios=-1 must be an integer >= 0"):
        TrainConfig(algo="ppo", env_id="UAVTerrain-v0", timesteps=64, bc="isaa", bc_scenarios=-1)
