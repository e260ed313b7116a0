"""The project's main job: every planner and every shipped agent on the same suite, one record per (policy,
scenario), aggregated into the report. Records are appended to ``records.jsonl`` as they are made, so an
interrupted run resumes where it stopped; the tables and plots are written atomically at the end.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.evaluate import RandomPolicy, evaluate_policy_on_suite, isaa_costs
from agents.records import EpisodeRecord
from agents.reference import PlannerPolicy
from agents.report import PolicySummary, aggregate, write_tables
from agents.suites import SuiteEntry

MODELS_DIR = Path(__file__).resolve().parent / "models"
DISCRETE, CONTINUOUS = "UAVTerrainDiscrete-v0", "UAVTerrain-v0"


@dataclass(frozen=True)
class PolicySpec:
    """A policy of the comparison: its name, the env it flies in, and how to build it."""

    name: str
    env_id: str
    build: Callable[[], Any]


def planner_specs() -> list[PolicySpec]:
    """The planners (lattice planners replay in the discrete env, the others are tracked in the continuous
    one) and the random baseline (the score's zero)."""
    return [
        PolicySpec("isaa", DISCRETE, lambda: PlannerPolicy("isaa")),
        PolicySpec("astar", DISCRETE, lambda: PlannerPolicy("astar")),
        PolicySpec("isaa-pursuit", CONTINUOUS, lambda: PlannerPolicy("isaa")),
        PolicySpec("eaco-csi", CONTINUOUS, lambda: PlannerPolicy("eaco-csi")),
        PolicySpec("fluid", CONTINUOUS, lambda: PlannerPolicy("fluid")),
        PolicySpec("random", CONTINUOUS, lambda: RandomPolicy(seed=0)),
    ]


def load_model(model_dir: Path) -> tuple[Any, dict[str, Any]]:
    """An SB3 model and its run config from ``model_dir`` (``model.zip`` + ``config.yaml``); a missing or corrupt
    file raises ValueError naming it. SB3 model files are pickles: load only files you trust."""
    cfg_file, zip_file = model_dir / "config.yaml", model_dir / "model.zip"
    for f in (cfg_file, zip_file):
        if not f.is_file():
            raise ValueError(f"missing model file {f}")
    try:
        cfg = yaml.safe_load(cfg_file.read_text())["config"]
    except (yaml.YAMLError, KeyError, TypeError) as exc:
        raise ValueError(f"corrupt model config {cfg_file}: {exc}") from exc
    from agents.train import algorithms

    try:
        model = algorithms()[cfg["algo"]].load(zip_file, device="cpu")
    except Exception as exc:  # SB3 raises many kinds (zipfile, pickle, torch) for a bad file
        raise ValueError(f"corrupt model file {zip_file}: {type(exc).__name__}: {exc}") from exc
    return model, cfg


def model_specs(models_dir: Path = MODELS_DIR) -> list[PolicySpec]:
    """One spec per shipped model directory (sorted by name)."""
    specs = []
    for d in sorted(p for p in models_dir.glob("*") if p.is_dir()):
        model, cfg = load_model(d)
        specs.append(PolicySpec(d.name, cfg["env_id"], lambda m=model: m))
    return specs


def _read_cache(path: Path) -> list[EpisodeRecord]:
    """Records already on disk; an incomplete last line (an interrupted append) is dropped."""
    if not path.is_file():
        return []
    out = []
    lines = path.read_text().splitlines()
    for k, line in enumerate(lines):
        try:
            out.append(EpisodeRecord.from_json(line))
        except ValueError:
            if k != len(lines) - 1:
                raise ValueError(f"{path}: line {k + 1} is not a valid record") from None
    return out


def _append(path: Path, record: EpisodeRecord) -> None:
    with open(path, "a") as f:
        f.write(record.to_json() + "\n")
        f.flush()
        os.fsync(f.fileno())


def run_comparison(
    entries: Sequence[SuiteEntry],
    specs: Sequence[PolicySpec],
    out_dir: Path,
    progress: Callable[[str], None] | None = None,
    paths: dict[tuple[str, str], np.ndarray] | None = None,
) -> list[EpisodeRecord]:
    """Run every spec on every scenario (skipping pairs already in ``out_dir/records.jsonl``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    cache = out_dir / "records.jsonl"
    records = _read_cache(cache)
    if records and not cache.read_text().endswith("\n"):  # drop a torn last line before appending
        with open(cache, "w") as f:
            f.writelines(r.to_json() + "\n" for r in records)
    done = {(r.policy, r.scenario) for r in records}
    refs = isaa_costs(entries)
    for spec in specs:
        todo = [e for e in entries if (spec.name, e.id) not in done]
        if not todo:
            continue
        if progress:
            progress(spec.name)
        policy = spec.build()
        new = evaluate_policy_on_suite(
            policy, spec.name, todo, spec.env_id, reference_costs=refs, paths=paths,
            on_record=lambda r: _append(cache, r),
        )  # fmt: skip
        records += new
    return records


def write_report(records: Sequence[EpisodeRecord], out_dir: Path, seed: int = 0) -> list[PolicySummary]:
    """Aggregate and write ``report.md`` / ``report.csv``; returns the summaries."""
    summaries = aggregate(records, seed=seed)
    write_tables(summaries, out_dir)
    return summaries


def clear_cache(out_dir: Path) -> None:
    """Remove the resumable record cache of ``out_dir``."""
    with contextlib.suppress(FileNotFoundError):
        (out_dir / "records.jsonl").unlink()
