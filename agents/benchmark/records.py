"""The per-episode record every policy produces in the harness, its JSON round trip, and the resumable cache of
a comparison's run directory: the ``records.jsonl`` file (read, appended, rewritten whole) and the lock that lets
one run at a time write there."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from agents.run_lock import RunLockedError, run_lock  # one lock for every run directory
from uav_env.io.atomic import atomic_path

OPTIONAL = ("duration_s", "energy_j")
"""Fields a record line may lack (it was written before they existed): they read as NaN."""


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
        planning_s: wall time spent planning (seconds): the planner's, or the planner sensor's field (its
            env's reset); 0 for learned policies without one.
        duration_s, energy_j: the flight time (seconds) and the energy (joules) the env's flight model gave the
            legs flown, in the wind met (gusts and turbulence included); NaN in records of older versions.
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
    duration_s: float = math.nan
    energy_j: float = math.nan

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
        if not isinstance(d, dict):
            raise ValueError(f"record line must be a JSON object, got {type(d).__name__}")
        names = [f.name for f in fields(cls) if f.name not in OPTIONAL]
        missing = sorted(set(names) - set(d))
        if missing:
            raise ValueError(f"record is missing field(s) {missing}")
        kw: dict[str, Any] = {}
        for f in fields(cls):
            if f.name not in d:  # an optional field (OPTIONAL) of a record made before it existed
                continue
            v = d[f.name]
            kind = {"float": float, "int": int, "bool": bool, "str": str}[str(f.type)]
            ok = isinstance(v, kind) and not (kind is int and isinstance(v, bool))
            if kind is float:  # numbers, and NaN/inf written as strings
                ok = (isinstance(v, (int, float)) and not isinstance(v, bool)) or v in ("nan", "inf", "-inf")
                v = float(v) if ok else v
            if not ok:
                raise ValueError(f"record field {f.name}={v!r} must be of type {kind.__name__}")
            kw[f.name] = v
        return cls(**kw)


# ---------------------------------------------------------------------------------------------- the cache file
def read_records(path: Path) -> list[EpisodeRecord]:
    """The records in ``path`` (none when it does not exist), one per (policy, scenario): a line repeated (or a
    later record of the same pair) replaces the earlier one, so nothing is counted twice. An incomplete last line
    (an interrupted append) is dropped; any other bad line raises ValueError naming the file and the line."""
    if not path.is_file():
        return []
    try:
        lines = path.read_text().splitlines()
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path} is not a text file of records: {exc}") from None
    out: dict[tuple[str, str], EpisodeRecord] = {}
    for k, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            record = EpisodeRecord.from_json(line)
        except ValueError as exc:
            if k == len(lines) - 1 and not path.read_bytes().endswith(b"\n"):
                break  # a torn append: the rerun recomputes that record
            raise ValueError(
                f"{path}: line {k + 1} is not a valid record ({exc}); fix or delete that line, or run with --fresh"
            ) from None
        out.pop((record.policy, record.scenario), None)
        out[(record.policy, record.scenario)] = record
    return list(out.values())


def append_record(path: Path, record: EpisodeRecord) -> None:
    """Append one record line to ``path`` and flush it to disk (an interrupted run keeps what it made)."""
    with open(path, "a") as f:
        f.write(record.to_json() + "\n")
        f.flush()
        os.fsync(f.fileno())


def write_records(path: Path, records: Iterable[EpisodeRecord]) -> None:
    """Rewrite ``path`` with ``records``, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text("".join(r.to_json() + "\n" for r in records))


__all__ = ["EpisodeRecord", "RunLockedError", "append_record", "read_records", "run_lock", "write_records"]
