"""Named potential fields for the env's planner sensor (``field_sensor=...``): a registry that the package which
knows how to compute them fills (``agents.shaping`` registers ``"bestcost-field"`` and ``"isaa-field"`` on import),
so that ``uav_env`` itself never imports a planner.

A potential function maps a Scenario to ``(values, palt_legs)`` or ``(values, palt_legs, dead_below)``, the
arguments of :func:`uav_env.envs.world_table.with_potential`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from uav_env.world.scenario import Scenario

PotentialFn = Callable[[Scenario], tuple[np.ndarray, float] | tuple[np.ndarray, float, float]]
_REGISTRY: dict[str, PotentialFn] = {}


def register_potential(name: str, fn: PotentialFn) -> None:
    """Register ``fn`` under ``name`` (a second registration of the name replaces the first)."""
    _REGISTRY[name] = fn


def registered_potentials() -> tuple[str, ...]:
    return tuple(sorted(_REGISTRY))


def potential_fn(name: str) -> PotentialFn:
    """The potential function ``name``; ValueError naming the registered ones (and how to get the built-in ones)."""
    if name not in _REGISTRY:
        raise ValueError(
            f"field_sensor={name!r} is not a registered potential {list(registered_potentials())}; the planner "
            "fields 'bestcost-field' and 'isaa-field' are registered by `import agents.shaping`"
        )
    return _REGISTRY[name]
