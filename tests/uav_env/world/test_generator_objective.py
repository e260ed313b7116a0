"""GeneratorConfig.objective: every drawn scenario flies under it, it draws nothing (the same windows, starts, goals
and winds), and a bad one is named."""

from __future__ import annotations

import numpy as np
import pytest

from uav_env.world.generator import GeneratorConfig, generate_scenario
from uav_env.world.objective import Objective, as_objective


@pytest.mark.parametrize(
    ("value", "want"),
    [("time", Objective("time")), ({"kind": "mix", "weights": [0.5, 0.5, 0]}, Objective("mix", (0.5, 0.5, 0.0)))],
)
def test_the_objective_is_set_and_draws_nothing(value: object, want: Objective) -> None:
    kw = {"size_m": (4000.0, 4000.0), "wind": {"speed_mps": (0.0, 15.0)}}
    a = generate_scenario(np.random.default_rng(3), **kw)
    b = generate_scenario(np.random.default_rng(3), objective=value, **kw)
    assert b.objective == want and a.objective == Objective()
    assert np.array_equal(a.start, b.start) and np.array_equal(a.goal, b.goal) and a.fields == b.fields
    assert np.array_equal(a.terrain.heights, b.terrain.heights)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("fast", r"GeneratorConfig.objective='fast' must be one of \['isaa', 'time', 'energy', 'mix'\]"),
        ({"kind": "time", "w": 1}, r"GeneratorConfig.objective: unknown key\(s\) \['w'\]; valid keys: \['kind'"),
        ({"kind": "mix", "weights": [-1, 0, 0]}, r"Objective.weights=\[-1, 0, 0\] must be three finite numbers"),
        (3, r"GeneratorConfig.objective=3 must be None, one of"),
    ],
)
def test_bad_objectives_are_named(value: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        GeneratorConfig(objective=value)  # type: ignore[arg-type]


def test_as_objective_keeps_none_and_objectives() -> None:
    assert as_objective(None) is None
    o = Objective("energy")
    assert as_objective(o) is o
