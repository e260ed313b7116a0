"""The project's main job: every planner and every shipped agent on the same suite, one record per (policy,
scenario), aggregated into the report. Records are appended to ``records.jsonl`` as they are made, so an
interrupted run resumes where it stopped; ``manifest.json`` keeps the suite and each policy's fingerprint, so
that records of a changed suite or a retrained model are recomputed, not reused. The tables and plots are
written atomically at the end.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

import uav_env
from agents.evaluate import RandomPolicy, evaluate_policy_on_suite, isaa_costs
from agents.records import EpisodeRecord
from agents.reference import PlannerPolicy
from agents.report import PolicySummary, aggregate, write_tables
from agents.suites import SuiteEntry
from uav_env.io import atomic_path

MODELS_DIR = Path(__file__).resolve().parent / "models"
DISCRETE, CONTINUOUS = "UAVTerrainDiscrete-v0", "UAVTerrain-v0"


@dataclass(frozen=True)
class PolicySpec:
    """A policy of the comparison: its name, the env it flies in, how to build it, and a fingerprint (what its
    cached records are valid for: the code version for planners, the model file's hash for agents)."""

    name: str
    env_id: str
    build: Callable[[], Any]
    fingerprint: str = ""


def planner_specs() -> list[PolicySpec]:
    """The planners (lattice planners replay in the discrete env, the others are tracked in the continuous
    one) and the random baseline (the score's zero)."""
    version = f"uav-terrain-gym {uav_env.__version__}"
    return [
        PolicySpec("isaa", DISCRETE, lambda: PlannerPolicy("isaa"), version),
        PolicySpec("astar", DISCRETE, lambda: PlannerPolicy("astar"), version),
        PolicySpec("isaa-pursuit", CONTINUOUS, lambda: PlannerPolicy("isaa"), version),
        PolicySpec("eaco-csi", CONTINUOUS, lambda: PlannerPolicy("eaco-csi"), version),
        PolicySpec("fluid", CONTINUOUS, lambda: PlannerPolicy("fluid"), version),
        PolicySpec("random", CONTINUOUS, lambda: RandomPolicy(seed=0), version),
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
        digest = hashlib.sha256((d / "model.zip").read_bytes()).hexdigest()[:16]
        specs.append(PolicySpec(d.name, cfg["env_id"], lambda m=model: m, f"sha256:{digest}"))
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
    # Cached records count only for the same suite and the same policy fingerprints (a retrained model or another
    # DEM under the same scenario ids must not reuse old results).
    manifest_file = out_dir / "manifest.json"
    manifest = json.loads(manifest_file.read_text()) if manifest_file.is_file() else {}
    suite_key = [[e.id, e.scenario.summary()] for e in entries]
    if manifest.get("suite") != suite_key:
        records = []
    old = manifest.get("policies", {})
    current = {s.name: s.fingerprint for s in specs}
    records = [r for r in records if old.get(r.policy) == current.get(r.policy, old.get(r.policy))]
    with atomic_path(manifest_file) as tmp:
        tmp.write_text(json.dumps({"suite": suite_key, "policies": {**old, **current}}))
    with atomic_path(cache) as tmp:  # rewrite what is kept (drops a torn last line too)
        tmp.write_text("".join(r.to_json() + "\n" for r in records))
    done = {(r.policy, r.scenario) for r in records}
    refs: dict[str, float] | None = None  # ISAA's costs, planned only when something is left to run
    for spec in specs:
        todo = [e for e in entries if (spec.name, e.id) not in done]
        if not todo:
            continue
        if refs is None:
            refs = isaa_costs(entries)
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
    for name in ("records.jsonl", "manifest.json"):
        with contextlib.suppress(FileNotFoundError):
            (out_dir / name).unlink()
