"""The project's main job: every planner and every shipped agent on the same suite, one record per (policy,
scenario), aggregated into the report. Records are appended to ``records.jsonl`` as they are made, so an
interrupted run resumes where it stopped; ``manifest.json`` keeps the suite and each policy's fingerprint, so
that records of a changed suite or a retrained model are recomputed, not reused. The tables and plots are
written atomically at the end.

Each (policy, scenario) episode is one job with a fresh policy, seeded by the scenario's position in the suite,
so a record does not depend on which other episodes ran before it, in which process, or on which backend
(``agents.parallel``: this process, a local process pool, or Ray).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache, partial
from pathlib import Path
from typing import Any

import numpy as np
import yaml

import uav_env
from agents.evaluate import RandomPolicy, evaluate_policy_on_suite, isaa_costs
from agents.parallel import JobRunner, check_workers, default_workers
from agents.records import EpisodeRecord
from agents.reference import PlannerPolicy
from agents.report import PolicySummary, aggregate, write_tables
from agents.suites import SuiteEntry
from uav_env.io.atomic import atomic_path

MODELS_DIR = Path(__file__).resolve().parent / "models"
DISCRETE, CONTINUOUS = "UAVTerrainDiscrete-v0", "UAVTerrain-v0"


@dataclass(frozen=True)
class PolicySpec:
    """A policy of the comparison: its name, the env it flies in, how to build it, and a fingerprint (what its
    cached records are valid for: the code version for planners, the model file's hash for agents). ``build`` is
    a picklable callable (a class or a ``functools.partial`` of a module-level function), so that the policy can
    be built inside a worker process. ``env_kwargs`` are the env options it needs (an agent's observation
    options, as it was trained with them); everything else about the env is the same for every policy."""

    name: str
    env_id: str
    build: Callable[[], Any]
    fingerprint: str = ""
    env_kwargs: dict[str, Any] = field(default_factory=dict)


# The env options that change what an agent observes: a shipped agent flies with the values it was trained with.
# The episode's length and reward stay the benchmark's, the same for every policy.
OBSERVATION_KEYS = ("patch_size", "alt_scale_m", "dist_scale_m")
REPLAN_DRIFT_M = 300.0  # how far a cell may drift before the replanning planners plan again


def observation_kwargs(cfg: dict[str, Any]) -> dict[str, Any]:
    """The observation options (``OBSERVATION_KEYS``) of a run config's ``env_kwargs``, which the agent flies with."""
    return {k: v for k, v in (cfg.get("env_kwargs") or {}).items() if k in OBSERVATION_KEYS}


def planner_specs(drifting: bool = False) -> list[PolicySpec]:
    """The planners (lattice planners replay in the discrete env, the others are tracked in the continuous
    one), the OMPL planners that are installed (``ompl-*`` in ``planners.available()``), and the random baseline
    (the score's zero). With ``drifting`` (a suite whose weather drifts), also ISAA and fluid planners that plan
    again from where the UAV is whenever a cell has drifted ``REPLAN_DRIFT_M`` (``isaa-replan``, ``fluid-replan``,
    pursued in the continuous env; the others plan once, at take-off)."""
    import planners

    version = f"uav-terrain-gym {uav_env.__version__}"
    ompl = sorted(n for n in planners.available() if n.startswith("ompl-"))
    return [
        PolicySpec("isaa", DISCRETE, partial(PlannerPolicy, "isaa"), version),
        PolicySpec("astar", DISCRETE, partial(PlannerPolicy, "astar"), version),
        PolicySpec("isaa-pursuit", CONTINUOUS, partial(PlannerPolicy, "isaa"), version),
        PolicySpec("eaco-csi", CONTINUOUS, partial(PlannerPolicy, "eaco-csi"), version),
        PolicySpec("fluid", CONTINUOUS, partial(PlannerPolicy, "fluid"), version),
        *(PolicySpec(n, CONTINUOUS, partial(PlannerPolicy, n), version) for n in ompl),
        *(
            PolicySpec(f"{n}-replan", CONTINUOUS, partial(PlannerPolicy, n, replan_drift_m=REPLAN_DRIFT_M), version)
            for n in (("isaa", "fluid") if drifting else ())
        ),
        PolicySpec("random", CONTINUOUS, partial(RandomPolicy, seed=0), version),
    ]


def read_model_config(model_dir: Path) -> dict[str, Any]:
    """The run config of the model in ``model_dir`` (``config.yaml``, beside ``model.zip``); a missing file or a
    corrupt config raises ValueError naming it."""
    cfg_file, zip_file = model_dir / "config.yaml", model_dir / "model.zip"
    for f in (cfg_file, zip_file):
        if not f.is_file():
            raise ValueError(f"missing model file {f}")
    try:
        return yaml.safe_load(cfg_file.read_text())["config"]
    except (yaml.YAMLError, KeyError, TypeError) as exc:
        raise ValueError(f"corrupt model config {cfg_file}: {exc}") from exc


def load_model(model_dir: Path) -> tuple[Any, dict[str, Any]]:
    """An SB3 model and its run config from ``model_dir`` (``model.zip`` + ``config.yaml``); a missing or corrupt
    file raises ValueError naming it. SB3 model files are pickles: load only files you trust."""
    cfg = read_model_config(model_dir)
    zip_file = model_dir / "model.zip"
    from agents.train import algorithms

    try:
        model = algorithms()[cfg["algo"]].load(zip_file, device="cpu")
    except Exception as exc:  # SB3 raises many kinds (zipfile, pickle, torch) for a bad file
        raise ValueError(f"corrupt model file {zip_file}: {type(exc).__name__}: {exc}") from exc
    return model, cfg


def model_fingerprint(model_dir: Path) -> str:
    """``sha256:<16 hex>`` of ``model_dir/model.zip``: what the cached records of the model are valid for."""
    return "sha256:" + hashlib.sha256((Path(model_dir) / "model.zip").read_bytes()).hexdigest()[:16]


@lru_cache(maxsize=16)
def shipped_model(model_dir: str, fingerprint: str) -> Any:
    """The SB3 model in ``model_dir``, loaded once per process; ValueError when its file is no longer the one
    with ``fingerprint`` (it was replaced after the comparison started)."""
    found = model_fingerprint(Path(model_dir))
    if found != fingerprint:
        raise ValueError(f"model file {Path(model_dir) / 'model.zip'} changed: {found}, expected {fingerprint}")
    return load_model(Path(model_dir))[0]


def model_specs(models_dir: Path = MODELS_DIR) -> list[PolicySpec]:
    """One spec per shipped model directory (sorted by name); each model is loaded here once, so that a missing
    or corrupt file fails before anything runs, and again in each worker process that flies it."""
    specs = []
    for d in sorted(p for p in models_dir.glob("*") if p.is_dir()):
        cfg = read_model_config(d)
        fp = model_fingerprint(d)
        shipped_model(str(d), fp)
        specs.append(PolicySpec(d.name, cfg["env_id"], partial(shipped_model, str(d), fp), fp, observation_kwargs(cfg)))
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


@dataclass(frozen=True)
class EpisodeJob:
    """One (policy, scenario) episode of the comparison: the scenario's position in the suite seeds its episode,
    and ``reference_cost`` is ISAA's cost there (for the cost ratio)."""

    spec: PolicySpec
    entry: SuiteEntry
    index: int
    reference_cost: float


def run_episode_job(job: EpisodeJob) -> tuple[EpisodeRecord, np.ndarray | None]:
    """The record of one episode (a fresh policy from ``job.spec.build``) and the flown (N, 3) path."""
    name, sid = job.spec.name, job.entry.id
    flown: dict[tuple[str, str], np.ndarray] = {}
    [record] = evaluate_policy_on_suite(
        job.spec.build(), name, [job.entry], job.spec.env_id, env_kwargs=job.spec.env_kwargs,
        reference_costs={sid: job.reference_cost}, seed=job.index, paths=flown,
    )  # fmt: skip
    return record, flown.get((name, sid))


def isaa_cost_job(entry: SuiteEntry) -> float:
    """ISAA's plan cost on one scenario (inf where it fails): the reference of ``cost_ratio_isaa``."""
    return isaa_costs([entry])[entry.id]


def run_comparison(
    entries: Sequence[SuiteEntry],
    specs: Sequence[PolicySpec],
    out_dir: Path,
    progress: Callable[[int, int, str], None] | None = None,
    paths: dict[tuple[str, str], np.ndarray] | None = None,
    workers: int | None = 1,
    ray_address: str | None = None,
) -> list[EpisodeRecord]:
    """Run every spec on every scenario (skipping pairs already in ``out_dir/records.jsonl``), one job per
    (policy, scenario): in this process (``workers=1``), in a local pool of ``workers`` processes (None: one
    per usable CPU, at most one per job) or as Ray tasks (``ray_address``, see ``agents.parallel.JobRunner``).

    Each record is appended to ``records.jsonl`` here as its job completes; at the end the file is rewritten
    in the canonical order (specs, then scenarios: the order of the returned records), so that the records
    and the file are the same on every backend, timings aside. ``progress(done, total, policy)`` is called as
    episodes complete; ``paths`` receives each flown path under (policy, scenario id)."""
    check_workers(workers)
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
    todo = [(spec, k, e) for spec in specs for k, e in enumerate(entries) if (spec.name, e.id) not in done]
    if todo:
        n_workers = workers if workers is not None else default_workers(len(todo))
        with JobRunner(workers=n_workers, ray_address=ray_address) as runner:
            # ISAA's costs, planned only where something is left to run
            needed = sorted({k for _, k, _ in todo})
            costs = dict(zip(needed, runner.map(isaa_cost_job, [entries[k] for k in needed]), strict=True))
            jobs = [EpisodeJob(spec, e, k, costs[k]) for spec, k, e in todo]
            finished: list[int] = []
            if progress:
                progress(0, len(jobs), jobs[0].spec.name)

            def keep(i: int, result: tuple[EpisodeRecord, np.ndarray | None]) -> None:
                record, flown = result
                finished.append(i)
                _append(cache, record)
                records.append(record)
                if paths is not None and flown is not None:
                    paths[(record.policy, record.scenario)] = flown
                if progress:
                    progress(len(finished), len(jobs), record.policy)

            runner.map(run_episode_job, jobs, on_result=keep)
    records = canonical_order(records, specs, entries)
    with atomic_path(cache) as tmp:
        tmp.write_text("".join(r.to_json() + "\n" for r in records))
    return records


def canonical_order(
    records: Sequence[EpisodeRecord], specs: Sequence[PolicySpec], entries: Sequence[SuiteEntry]
) -> list[EpisodeRecord]:
    """The records by spec, then by scenario in suite order (cached records of policies not in ``specs`` last,
    in the order they were found)."""
    rank = {s.name: k for k, s in enumerate(specs)}
    for r in records:
        rank.setdefault(r.policy, len(rank))
    where = {e.id: k for k, e in enumerate(entries)}
    return sorted(records, key=lambda r: (rank[r.policy], where.get(r.scenario, len(where))))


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
