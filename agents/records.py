"""The per-episode record every policy produces in the harness, and its JSON round trip (for the resumable
cache)."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields
from typing import Any


@dataclass(frozen=True)
class EpisodeRecord:
    """One episode of one policy on one scenario.

    Attributes:
        policy: the policy's name ("isaa", "random", "ppo-continuous", ...).
        scenario: the scenario's id in its suite ("test/017").
        success: the goal was reached.
        collision: what was hit ("" when nothing).
        episode_return: the env's undiscounted return.
        cost: ``path_cost`` of the flown path (world-model units).
        cost_ratio_isaa: cost / ISAA's cost on the same scenario (NaN when unknown or not successful).
        length_m, max_climb_deg, threat_exposure, min_clearance_m: ``path_metrics`` of the flown path.
        steps: env steps.
        decision_s: mean wall time per decision (seconds), planning excluded.
        planning_s: wall time spent planning (seconds; 0 for learned policies).
    """

    policy: str
    scenario: str
    success: bool
    collision: str
    episode_return: float
    cost: float
    cost_ratio_isaa: float
    length_m: float
    max_climb_deg: float
    threat_exposure: float
    min_clearance_m: float
    steps: int
    decision_s: float
    planning_s: float

    def to_json(self) -> str:
        """One JSON line (NaN and inf written as strings so the line stays valid JSON)."""
        d: dict[str, Any] = asdict(self)
        for k, v in d.items():
            if isinstance(v, float) and not math.isfinite(v):
                d[k] = str(v)
        return json.dumps(d)

    @classmethod
    def from_json(cls, line: str) -> EpisodeRecord:
        """Inverse of :meth:`to_json`; a malformed line raises ValueError naming what is wrong."""
        try:
            d = json.loads(line)
        except json.JSONDecodeError as exc:
            raise ValueError(f"record line is not JSON: {exc}") from exc
        names = [f.name for f in fields(cls)]
        missing = sorted(set(names) - set(d))
        if missing:
            raise ValueError(f"record is missing field(s) {missing}")
        kw = {}
        for f in fields(cls):
            v = d[f.name]
            kw[f.name] = float(v) if f.type == "float" else v
        return cls(**kw)
