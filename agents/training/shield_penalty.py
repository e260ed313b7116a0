"""The shield penalty (run key ``shield_penalty``): in a shield mix (``shield_share``), a plain env's leg whose action
fails the safety shield's test (the leg is feasible and an escape follows it) costs ``shield_penalty`` reward, so the
plain envs learn where the shield steps in, legs before the terrain, instead of from the crash alone. The escape's
look-ahead is the run key ``shield_penalty_legs`` (default: the shielded half's ``shield_legs``); a longer one flags
little more (a climb at the limit that clears 3 legs mostly clears 8). Nothing is replaced: the plain env flies the
action it was given. (A shielded env replaces exactly these actions, with its own ``shield_legs``, but where no
action of its grid passes either.)

Alshiekh et al. ("Safe reinforcement learning via shielding", AAAI 2018) punish the actions their shield corrects;
here the shield only judges, in the envs that fly without it. The test is the shield's own
(``uav_env.envs._shield_kernel._safe``, from the env's state and the gust it meets now), compiled in
:mod:`agents.training._shield_penalty_kernel`. It draws nothing, so a run with it is deterministic and resumes
exactly. Training only: the penalty is not part of the env's reward, and a policy flies without it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from agents.training._shield_penalty_kernel import unsafe_actions
from uav_env.envs.vector import UAVTerrainVectorEnv


@dataclass(frozen=True)
class ShieldPenalty:
    """Attributes: ``penalty`` the reward a flagged leg loses (> 0); ``legs`` the escape's look-ahead (>= 1)."""

    penalty: float
    legs: int

    def flags(self, venv: UAVTerrainVectorEnv, actions: np.ndarray) -> np.ndarray:
        """(num_envs,) bool: whether each env's action ``actions`` ((num_envs, 2) in [-1, 1]) fails the shield's test
        with ``legs`` legs of escape, from the state the env is in now (before the step that flies it)."""
        if venv.discrete:
            raise ValueError("the shield penalty needs the continuous env (UAVTerrain-v0): the shield's actions")
        a = np.ascontiguousarray(actions, dtype=np.float64)
        if a.shape != (venv.num_envs, 2):
            raise ValueError(f"actions must have shape ({venv.num_envs}, 2), got shape {a.shape}")
        out = np.zeros(venv.num_envs, dtype=np.bool_)
        # the env's world table, kernel cfg and state (what its own step reads)
        unsafe_actions(venv._table.tables, venv._cfg, venv._state, a, int(self.legs), out)
        return out


def shield_flag_rate(venv: Any) -> float | None:
    """The share of the penalised envs' legs the shield's test flagged since the last call (over the plain
    half of a shield mix; nan when no leg was checked), or None for a run without the shield penalty. Resets the
    counters."""
    parts = getattr(venv, "parts", (venv,))
    judged = [p for p in parts if getattr(p, "penalty", None) is not None]
    if not judged:
        return None
    flagged, checked = sum(p.flagged for p in judged), sum(p.checked for p in judged)
    for p in judged:
        p.flagged = p.checked = 0
    return flagged / checked if checked else float("nan")
