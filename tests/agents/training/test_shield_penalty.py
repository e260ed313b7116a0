"""The shield penalty (run key ``shield_penalty``): a plain env's leg loses the penalty exactly where its action fails
the env's own shield's test (through turbulence and gusts: the shielded env replaces those actions, but where no
action of its grid passes), a longer look-ahead never flags less, nothing else of the step changes, only the mix's
plain half is judged, a run with it is deterministic and logs the flagged share, and bad settings are refused
naming them."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from agents.training.build import build_vec_env
from agents.training.run import train
from agents.training.sb3_vec import NativeVecEnv
from agents.training.shield_penalty import ShieldPenalty, shield_flag_rate
from tests.agents.training.test_run_guards import _weights
from tests.agents.training.test_shield_share import FIXED, POOLED, config
from uav_env.envs import _env_kernels as K
from uav_env.envs._shield_kernel import GRID
from uav_env.envs.vector import UAVTerrainVectorEnv

WEATHER = {"turbulence": "moderate", "gusts": {"rate_per_min": 6, "amplitude_mps": (4.0, 10.0)}}


def _venv(shield_legs: int, n: int = 6) -> UAVTerrainVectorEnv:
    return UAVTerrainVectorEnv(
        num_envs=n,
        max_episode_steps=60,
        autoreset_mode=AutoresetMode.SAME_STEP,
        scenario="jacksboro",
        shield_legs=shield_legs,
        **WEATHER,
    )


def _actions(rng: np.random.Generator, n: int) -> np.ndarray:
    """Mostly dives and hard turns (what the shield replaces near the terrain), some gentle actions."""
    a = rng.uniform(-1, 1, (n, 2))
    a[:, 1] = np.where(rng.random(n) < 0.7, -1.0, a[:, 1])
    return a


def test_the_judge_is_the_shield_of_the_env_that_flies_it() -> None:
    """The shielded env replaces exactly the flagged actions, but where no action of its grid passes either."""
    venv = _venv(3)
    venv.reset(seed=11)
    judge = ShieldPenalty(1.0, 3)
    grid = [np.array([b0, b1]) for b0 in GRID for b1 in GRID]
    rng = np.random.default_rng(0)
    seen, kept = [], 0
    for _ in range(150):
        a = _actions(rng, venv.num_envs)
        flags = judge.flags(venv, a)
        hopeless = np.all([judge.flags(venv, np.tile(g, (venv.num_envs, 1))) for g in grid], axis=0)
        _, _, term, trunc, _ = venv.step(a)
        flown = venv._state.fst[:, [K.FS_A0, K.FS_A1]]
        live = ~(term | trunc)  # an ended env is reset within the step; its state is the next episode's
        replaced = (flown != a).any(axis=1)
        np.testing.assert_array_equal(replaced[live], (flags & ~hopeless)[live])
        kept += int((flags & hopeless & live).sum())
        seen.extend(flags[live])
    assert 0 < np.mean(seen) < 1  # both kinds of legs were judged
    assert kept < sum(seen)  # most flagged actions had a safe neighbour the shield took


def test_a_longer_look_ahead_never_flags_less() -> None:
    """An escape of 8 legs begins with one of 3: what fails 3 legs of look-ahead fails 8 (over Jacksboro's gentle
    ground a climb that clears 3 legs mostly clears 8, so the two may flag alike)."""
    venv = _venv(0)
    venv.reset(seed=2)
    rng = np.random.default_rng(3)
    short, long_ = [], []
    for _ in range(100):
        a = _actions(rng, venv.num_envs)
        short.append(ShieldPenalty(1.0, 3).flags(venv, a))
        long_.append(ShieldPenalty(1.0, 8).flags(venv, a))
        venv.step(a)
    short, long_ = np.array(short), np.array(long_)
    assert not (short & ~long_).any() and long_.sum() >= short.sum() > 0


def test_a_penalised_plain_env_steps_as_without_it_less_the_penalty() -> None:
    judged = NativeVecEnv(_venv(0), ShieldPenalty(2.5, 3))
    free = NativeVecEnv(_venv(0))
    for v in (judged, free):
        v.seed(4)
        v.reset()
    rng = np.random.default_rng(1)
    total = 0
    for _ in range(80):
        a = _actions(rng, judged.num_envs)
        flags = judged.penalty.flags(judged.venv, a)
        total += int(flags.sum())
        for v in (judged, free):
            v.step_async(a)
        o1, r1, d1, _ = judged.step_wait()
        o0, r0, d0, _ = free.step_wait()
        np.testing.assert_array_equal(o1, o0)  # nothing is replaced: the plain env flies what it was given
        np.testing.assert_array_equal(d1, d0)
        np.testing.assert_allclose(r1, r0 - 2.5 * flags, rtol=0, atol=1e-5)
    assert total > 0 and (judged.flagged, judged.checked) == (total, 80 * judged.num_envs)
    assert shield_flag_rate(judged) == pytest.approx(total / (80 * judged.num_envs))
    assert (judged.flagged, judged.checked) == (0, 0)  # read and reset
    assert np.isnan(shield_flag_rate(judged)) and shield_flag_rate(free) is None


def test_the_mix_judges_its_plain_half_with_the_shielded_half_s_look_ahead() -> None:
    mix = build_vec_env(config(FIXED, hyperparams={"shield_share": 0.25, "shield_penalty": 3.0}))
    plain, shielded = mix.parts
    assert plain.penalty == ShieldPenalty(3.0, 3) and shielded.penalty is None
    longer = build_vec_env(
        config(FIXED, hyperparams={"shield_share": 0.25, "shield_penalty": 3.0, "shield_penalty_legs": 8})
    )
    assert longer.parts[0].penalty == ShieldPenalty(3.0, 8)
    with pytest.raises(ValueError, match=r"for envs that fly without the shield \(shield_legs=0\)"):
        NativeVecEnv(_venv(3, n=1), ShieldPenalty(1.0, 3))


def test_a_penalised_run_is_deterministic_and_logs_the_flagged_share(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("UAV_POOL_CACHE", str(tmp_path / "cache"))
    hyper = {"shield_share": 0.5, "pool_size": 3, "pool_refresh": 1, "shield_penalty": 5.0}
    runs = [
        train(config(POOLED, timesteps=256, hyperparams=hyper, eval_freq=128), tmp_path / name) for name in ("a", "b")
    ]
    np.testing.assert_array_equal(_weights(runs[0]), _weights(runs[1]))
    with open(tmp_path / "a" / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["timesteps"] for r in rows] == ["0.0", "128.0", "256.0"] and rows[0]["shield_flags_plain"] == ""
    assert all(0.0 <= float(r["shield_flags_plain"]) <= 1.0 for r in rows[1:])  # the share since the last row
    # the penalty is what was trained with: without it the same seed gives other weights
    free = train(config(POOLED, timesteps=256, hyperparams=hyper | {"shield_penalty": None}), tmp_path / "c")
    assert not np.array_equal(_weights(free), _weights(runs[0]))


@pytest.mark.parametrize(
    ("hyper", "message"),
    [
        ({"shield_penalty": 5.0}, r"shield_penalty=5.0 penalises the plain envs of a shield mix; it needs --hyper"),
        ({"shield_share": 0.5, "shield_penalty": 0.0}, r"shield_penalty=0.0 \(the reward a plain leg .*\) must be"),
        ({"shield_share": 0.5, "shield_penalty": True}, r"shield_penalty=True .* must be a finite number > 0"),
        ({"shield_share": 0.5, "shield_penalty": float("inf")}, r"shield_penalty=inf .* finite number > 0"),
        ({"shield_share": 0.5, "shield_penalty": 1.0, "shield_penalty_legs": 0}, r"shield_penalty_legs=0 \(the"),
        ({"shield_share": 0.5, "shield_penalty": 1.0, "shield_penalty_legs": 21}, r"integer in \[1, 20\]"),
        ({"shield_share": 0.5, "shield_penalty": 1.0, "shield_penalty_legs": 2.5}, r"shield_penalty_legs=2.5 "),
        ({"shield_share": 0.5, "shield_penalty_legs": 8}, r"shield_penalty_legs=8 is the .* needs --hyper shield_pen"),
    ],
)
def test_bad_settings_are_refused_naming_them(hyper, message) -> None:
    with pytest.raises(ValueError, match=message):
        config(FIXED, hyperparams=hyper)
