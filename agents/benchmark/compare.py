"""The project's main job: every planner and every shipped agent on the same suite, one record per (policy,
scenario), aggregated into the report. Records are appended to ``records.jsonl`` as they are made, so an
interrupted run resumes where it stopped; ``manifest.json`` keeps a fingerprint of each scenario (by id) and of
each policy, so that records of a changed scenario, a changed planner or a retrained model are recomputed, not
reused, and records of other policies or other scenarios (a longer ``--n``) are kept. One run at a time writes a
run directory (``records.run_lock``). The tables and plots are written atomically at the end.

A planner's fingerprint is what determines its records: its parameters, the code it runs (the planner's own
sub-package, the shared planner and world-model code, the env and the harness) and the data files in its
sub-package (the G-FCNN weights); an agent's is its model file and the same env and harness code. The code is
hashed file by file (so an edited, uncommitted planner is never mistaken for the committed one).

Each (policy, scenario) episode is one job with a fresh policy, seeded by the scenario's position in the suite,
so a record does not depend on which other episodes ran before it, in which process, or on which backend
(``agents.parallel``: this process, a local process pool, or Ray).
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import importlib
import json
import math
import pickle
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache, partial
from pathlib import Path
from typing import Any

import numpy as np

from agents.benchmark.evaluate import RandomPolicy, evaluate_policy_on_suite, isaa_costs
from agents.benchmark.records import EpisodeRecord, append_record, read_records, run_lock, write_records
from agents.benchmark.report import PolicySummary, aggregate, write_tables
from agents.benchmark.suites import SuiteEntry
from agents.fingerprint import REPO_ROOT, files_fingerprint
from agents.loader import MODELS_DIR, load_model, observation_kwargs, read_model_config
from agents.parallel import JobRunner, check_workers, default_workers
from agents.reference import PlannerPolicy
from planners.base import FLIGHTS, PLANNERS, available, parameters, planner_spec
from uav_env.envs.env import check_shield_legs
from uav_env.io.atomic import atomic_path

DISCRETE, CONTINUOUS = FLIGHTS["replay"], FLIGHTS["pursuit"]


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
    model_dir: str = ""  # an agent's model directory ("" for planners)


# A shipped agent flies with the observation options it was trained with (agents.loader.observation_kwargs); the
# episode's length and reward stay the benchmark's, the same for every policy.
REPLAN_DRIFT_M = 300.0  # how far a cell may drift before the replanning planners plan again
REPLAN_WIND_MPS = 2.0  # how far the wind met may depart from the forecast before they plan again, m/s


# The code every policy's records depend on: the world model and the env (all of uav_env), the harness and the
# record, and ISAA (the reference of every record's cost ratio); planners add the planner interface, smoothing,
# the reference-policy adapter and their own sub-package.
HARNESS_CODE = (
    "uav_env",
    "agents/benchmark/evaluate.py",
    "agents/benchmark/records.py",
    "agents/benchmark/suites.py",
    "planners/search",
)
TIMING = "timing:warm"  # records timed after a warm-up (warm_up); records of cold timings are recomputed
PLANNER_CODE = ("planners/__init__.py", "planners/base.py", "planners/smoothing.py", "agents/reference.py")


def planner_fingerprint(planner: str, **params: Any) -> str:
    """What the records of ``PlannerPolicy(planner, **params)`` depend on: ``planner:<name>`` with the adapter's
    ``params`` and the planner's default parameters, and the hash (:func:`files_fingerprint`) of its code and
    data (its own sub-package, e.g. ``planners/fluid`` with the G-FCNN weights, plus :data:`PLANNER_CODE` and
    :data:`HARNESS_CODE`)."""
    cls = parameters(planner)  # defined in the planner's module
    module = Path(importlib.import_module(cls.__module__).__file__ or "")
    package = str(module.parent.relative_to(REPO_ROOT)) if module.is_relative_to(REPO_ROOT) else cls.__module__
    try:
        defaults = repr(cls())
    except TypeError:  # a parameter without a default
        defaults = cls.__name__
    code = files_fingerprint((package, *PLANNER_CODE, *HARNESS_CODE))
    return f"planner:{planner} {sorted(params.items())!r} {defaults} code {code} {TIMING}"


def random_fingerprint(seed: int = 0) -> str:
    """What the random baseline's records depend on: its seed and the harness code."""
    return f"random seed={seed} code {files_fingerprint(HARNESS_CODE)} {TIMING}"


def planner_specs(drifting: bool = False, windy: bool = False) -> list[PolicySpec]:
    """The planners the registry marks for the benchmark (``PlannerSpec.benchmark``, those of an optional extra
    only where it imports: OMPL's), in the registry's order, each flown as its entry says (``PlannerSpec.flies``):
    first every replay in the discrete env, then every pursuit in the continuous one; a planner is named after
    itself in the env of its first flight and ``<name>-<flight>`` in the other (``isaa-pursuit``). With
    ``drifting`` (a suite whose weather drifts), also the planners that replan (``PlannerSpec.replans``) as
    ``<name>-replan``, pursued, planning again from where the UAV is whenever a cell has drifted
    ``REPLAN_DRIFT_M`` (the others plan once, at take-off). With ``windy`` (a suite with wind), also each
    planner's wind-blind baseline (``<name>-blind``, ``PlannerSpec.blind``), flown the same ways, and the replanning
    planners replan when the wind they meet departs from their forecast by ``REPLAN_WIND_MPS``
    (``agents.reference.PlannerPolicy``). With either, also ``isaa-ctg`` (:func:`field_pursuit_spec`: ISAA's
    cost-to-go decided again at every leg). Last, the random
    baseline (the score's zero). Each planner's fingerprint is :func:`planner_fingerprint`."""

    def spec(name: str, env_id: str, planner: str, **kw: Any) -> PolicySpec:
        fingerprint = f"{env_id} {planner_fingerprint(planner, **kw)}"  # the env it flies in counts too
        return PolicySpec(name, env_id, partial(PlannerPolicy, planner, **kw), fingerprint)

    names = set(available())
    entries = [(n, planner_spec(n)) for n in PLANNERS if n in names and planner_spec(n).benchmark]
    entries = [(n, e) for n, e in entries if windy or not e.blind]
    specs = [
        spec(n if e.flies[0] == flight else f"{n}-{flight}", FLIGHTS[flight], n)
        for blind in (False, True)  # the wind-blind baselines after the planners that see the wind
        for flight in FLIGHTS
        for n, e in entries
        if flight in e.flies and e.blind == blind
    ]
    if drifting or windy:
        rule: dict[str, float] = {"replan_drift_m": REPLAN_DRIFT_M} if drifting else {}
        rule.update({"replan_wind_mps": REPLAN_WIND_MPS} if windy else {})
        replans = [n for n, e in entries if e.replans and not e.blind]
        specs += [spec(f"{n}-replan", FLIGHTS["pursuit"], n, **rule) for n in replans]
        specs.append(field_pursuit_spec())
    random = PolicySpec("random", CONTINUOUS, partial(RandomPolicy, seed=0), f"{CONTINUOUS} {random_fingerprint(0)}")
    return [*specs, random]


FIELD_PURSUIT_CODE = ("agents/training/ctg_expert_continuous.py",)


def field_pursuit_spec() -> PolicySpec:
    """``isaa-ctg``: ISAA's cost-to-go field pursued leg by leg in the continuous env
    (``agents.training.ctg_expert_continuous.ContinuousCostToGoExpert``, the continuous agents' DAgger expert): the
    field is computed once per window under the objective and the forecast (its planning time), then each leg takes
    the shield-accepted action that minimises the leg's cost plus the field where it lands, in the wind met."""
    from agents.training.ctg_expert_continuous import ContinuousCostToGoExpert

    code = files_fingerprint((*FIELD_PURSUIT_CODE, *PLANNER_CODE, *HARNESS_CODE))
    return PolicySpec("isaa-ctg", CONTINUOUS, ContinuousCostToGoExpert, f"{CONTINUOUS} isaa-ctg code {code} {TIMING}")


def model_fingerprint(model_dir: Path) -> str:
    """``sha256:<16 hex>`` of ``model_dir/model.zip``: which model file flies (``shipped_model`` checks it)."""
    return "sha256:" + hashlib.sha256((Path(model_dir) / "model.zip").read_bytes()).hexdigest()[:16]


@lru_cache(maxsize=16)
def shipped_model(model_dir: str, fingerprint: str) -> Any:
    """The SB3 model in ``model_dir``, loaded once per process; ValueError when its file is no longer the one
    with ``fingerprint`` (it was replaced after the comparison started)."""
    found = model_fingerprint(Path(model_dir))
    if found != fingerprint:
        raise ValueError(f"model file {Path(model_dir) / 'model.zip'} changed: {found}, expected {fingerprint}")
    return load_model(Path(model_dir))[0]


def model_specs(models_dir: Path = MODELS_DIR, shield_legs: int = 0) -> list[PolicySpec]:
    """One spec per shipped model directory (sorted by name), from its ``config.yaml`` and the hash of its
    ``model.zip``; no model is loaded here (only those flown are, :func:`check_models` and each worker process
    that flies one). A missing ``models_dir``, or one that holds no model directory, raises ValueError naming it
    (an agent is never left out without a word). The fingerprint is the model file's hash with the harness code's.
    ``shield_legs`` > 0 adds ``<name>+shield`` for each continuous agent: the same model flown with the env's
    safety shield (``EnvConfig.shield_legs``)."""
    check_shield_legs(shield_legs)
    models_dir = Path(models_dir)
    if not models_dir.is_dir():
        raise ValueError(f"models directory {str(models_dir)!r} does not exist (use --no-agents for planners only)")
    dirs = sorted(p for p in models_dir.glob("*") if p.is_dir())
    if not dirs:
        raise ValueError(
            f"models directory {str(models_dir)!r} holds no model (a folder with model.zip and config.yaml); "
            "use --no-agents for planners only"
        )
    specs = []
    for d in dirs:
        cfg = read_model_config(d)
        fp = model_fingerprint(d)
        kw = observation_kwargs(cfg)
        variants = [(d.name, kw)]
        if shield_legs and cfg["env_id"] == CONTINUOUS:
            variants.append((f"{d.name}+shield", {**kw, "shield_legs": shield_legs}))
        build = partial(shipped_model, str(d), fp)
        for name, env_kw in variants:
            fingerprint = f"{fp} {sorted(env_kw.items())!r} code {files_fingerprint(HARNESS_CODE)} {TIMING}"
            specs.append(PolicySpec(name, cfg["env_id"], build, fingerprint, env_kw, model_dir=str(d)))
    return specs


def check_models(specs: Sequence[PolicySpec]) -> None:
    """Load the model of each agent among ``specs`` once (each file once), so that a corrupt or mismatched model
    fails before any episode runs; models not among ``specs`` are not read."""
    for d in dict.fromkeys(s.model_dir for s in specs if s.model_dir):
        shipped_model(d, model_fingerprint(Path(d)))


def weather_options(turbulence: str | None, gusts_per_min: float | None) -> dict[str, Any]:
    """The env options of ``uav-compare --turbulence`` and ``--gusts`` (empty when neither is given)."""
    out: dict[str, Any] = {}
    if turbulence is not None:
        out["turbulence"] = turbulence
    if gusts_per_min is not None:
        if not (math.isfinite(gusts_per_min) and gusts_per_min > 0):
            raise ValueError(f"--gusts {gusts_per_min!r} must be a rate > 0 per minute")
        out["gusts"] = {"rate_per_min": float(gusts_per_min)}
    return out


def with_env_options(specs: Sequence[PolicySpec], options: dict[str, Any]) -> list[PolicySpec]:
    """``specs`` flying with the env options ``options`` too (the weather every policy meets: turbulence, gusts),
    their fingerprints extended by them."""
    return [
        dataclasses.replace(s, env_kwargs={**s.env_kwargs, **options}, fingerprint=f"{s.fingerprint} {options!r}")
        for s in specs
    ]


def select_policies(specs: Sequence[PolicySpec], names: Sequence[str], shield_legs: int = 0) -> list[PolicySpec]:
    """The specs named in ``names`` (``--policies``); with ``shield_legs``, naming an agent also selects its
    ``<name>+shield`` row. An unknown name raises ValueError listing the available ones."""
    available = [s.name for s in specs]
    unknown = sorted(set(names) - set(available))
    if unknown:
        raise ValueError(f"--policies: unknown policies {unknown}; available: {available}")
    wanted = set(names) | ({f"{n}+shield" for n in names} if shield_legs else set())
    return [s for s in specs if s.name in wanted]


@dataclass(frozen=True)
class EpisodeJob:
    """One (policy, scenario) episode of the comparison: the scenario's position in the suite seeds its episode,
    and ``reference_cost`` is ISAA's cost there (for the cost ratio)."""

    spec: PolicySpec
    entry: SuiteEntry
    index: int
    reference_cost: float


_WARM: set[tuple[str, str]] = set()  # the (policy, fingerprint) pairs this process has flown once already


def warm_up(job: EpisodeJob) -> bool:
    """Fly ``job``'s episode once, untimed and thrown away, the first time this process meets its policy, so that
    compiling numba's kernels (and torch's first call) is not counted in the decision and planning times of the
    records (a first ``uav-compare`` on a fresh install counted seconds of compile as planning). It flies a copy of
    the scenario, so that the timed run pays for its own grids and fields (a field the warm-up had cached made the
    first window of each worker look free to plan). Returns whether it flew."""
    key = (job.spec.name, job.spec.fingerprint)
    if key in _WARM:
        return False
    copy = SuiteEntry(job.entry.id, job.entry.scenario.replace())  # its own caches: the timed run builds its own
    evaluate_policy_on_suite(
        job.spec.build(), job.spec.name, [copy], job.spec.env_id, seed=job.index, env_kwargs=job.spec.env_kwargs
    )
    _WARM.add(key)
    return True


def run_episode_job(job: EpisodeJob) -> tuple[EpisodeRecord, np.ndarray | None]:
    """The record of one episode (a fresh policy from ``job.spec.build``, warmed up first: :func:`warm_up`) and
    the flown (N, 3) path."""
    warm_up(job)
    name, sid = job.spec.name, job.entry.id
    flown: dict[tuple[str, str], np.ndarray] = {}
    kw = {"env_kwargs": job.spec.env_kwargs, "reference_costs": {sid: job.reference_cost}, "paths": flown}
    [record] = evaluate_policy_on_suite(job.spec.build(), name, [job.entry], job.spec.env_id, seed=job.index, **kw)
    return record, flown.get((name, sid))


def isaa_cost_job(entry: SuiteEntry) -> float:
    """ISAA's plan cost on one scenario (inf where it fails): the reference of ``cost_ratio_isaa``."""
    return isaa_costs([entry])[entry.id]


def scenario_fingerprint(entry: SuiteEntry) -> str:
    """What a scenario's records depend on: its summary and ``sha256:<16 hex>`` of its terrain heights, start,
    goal, weather, obstacles, limits, cost weights, airframe and fields (another DEM under the same id is another
    scenario)."""
    sc = entry.scenario
    digest = hashlib.sha256(np.ascontiguousarray(sc.terrain.heights).tobytes())
    digest.update(repr((sc.terrain.cell_size, sc.start.tolist(), sc.goal.tolist(), sc.weather, sc.spheres)).encode())
    digest.update(repr((sc.no_fly, sc.limits, sc.weights, sc.airframe)).encode())
    if sc.fields:  # the environmental fields (wind, ...), whose reprs may abbreviate their arrays
        digest.update(pickle.dumps(sc.fields, protocol=5))
    return f"{sc.summary()}\nsha256:{digest.hexdigest()[:16]}"


def _read_manifest(path: Path) -> dict[str, Any]:
    """``manifest.json`` as ``{"scenarios": {id: fingerprint}, "policies": {name: fingerprint}}`` (empty when it
    does not exist; a manifest of an older layout counts as empty, so its records are recomputed); a corrupt
    file raises ValueError naming it."""
    if not path.is_file():
        return {"scenarios": {}, "policies": {}}
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(
            f"{path} is not valid JSON ({exc}); delete it to recompute every record of this directory"
        ) from None
    ok = isinstance(data, dict) and all(isinstance(data.get(k, {}), dict) for k in ("scenarios", "policies"))
    if not ok:
        raise ValueError(f"{path} is not a uav-compare manifest (a JSON object of 'scenarios' and 'policies')")
    return {"scenarios": dict(data.get("scenarios", {})), "policies": dict(data.get("policies", {}))}


def run_comparison(
    entries: Sequence[SuiteEntry],
    specs: Sequence[PolicySpec],
    out_dir: Path,
    progress: Callable[[int, int, str], None] | None = None,
    paths: dict[tuple[str, str], np.ndarray] | None = None,
    workers: int | None = 1,
    ray_address: str | None = None,
    fresh: bool = False,
    locked: bool = False,
) -> list[EpisodeRecord]:
    """Run every spec on every scenario (skipping pairs already in ``out_dir/records.jsonl``), one job per
    (policy, scenario): in this process (``workers=1``), in a local pool of ``workers`` processes (None: one
    per usable CPU, at most one per job) or as Ray tasks (``ray_address``, see ``agents.parallel.JobRunner``).

    The run holds ``out_dir``'s lock (``records.run_lock``: a second run into the same directory fails, naming
    the first; ``locked``: the caller holds it already, to write its report under it too). A cached record is
    reused when its scenario's and its policy's fingerprints are the ones in the manifest; ``fresh`` recomputes
    the records of ``specs`` on these scenarios (and only those). Records of other policies and of scenarios
    outside ``entries`` are kept in the file. Each record is appended to ``records.jsonl`` here as its job
    completes; at the end the file is rewritten in the canonical order (specs, then scenarios), so that the file
    is the same on every backend, timings aside.

    Returns the records of ``entries`` (those of ``specs`` first, in canonical order, then other cached
    policies). ``progress(done, total, policy)`` is called as episodes complete; ``paths`` receives each flown
    path under (policy, scenario id)."""
    check_workers(workers)
    out_dir.mkdir(parents=True, exist_ok=True)
    with contextlib.nullcontext() if locked else run_lock(out_dir):
        return _run_locked(entries, specs, out_dir, progress, paths, workers, ray_address, fresh)


def _run_locked(
    entries: Sequence[SuiteEntry],
    specs: Sequence[PolicySpec],
    out_dir: Path,
    progress: Callable[[int, int, str], None] | None,
    paths: dict[tuple[str, str], np.ndarray] | None,
    workers: int | None,
    ray_address: str | None,
    fresh: bool,
) -> list[EpisodeRecord]:
    """:func:`run_comparison` with the directory's lock held."""
    cache, manifest_file = out_dir / "records.jsonl", out_dir / "manifest.json"
    manifest = _read_manifest(manifest_file)
    records = read_records(cache)
    # a record counts only for the scenario and the policy it was made for (another DEM under the same ids, a
    # changed planner or a retrained model must not reuse old results)
    scenarios = {e.id: scenario_fingerprint(e) for e in entries}
    policies = {s.name: s.fingerprint for s in specs}
    known_scenarios = {**manifest["scenarios"], **scenarios}
    known_policies = {**manifest["policies"], **policies}
    selected = {s.name for s in specs}

    def valid(r: EpisodeRecord) -> bool:
        if manifest["scenarios"].get(r.scenario) != known_scenarios.get(r.scenario):
            return False
        if manifest["policies"].get(r.policy) != known_policies.get(r.policy):
            return False
        return not (fresh and r.policy in selected and r.scenario in scenarios)

    records = [r for r in records if valid(r) and r.scenario in known_scenarios and r.policy in known_policies]
    with atomic_path(manifest_file) as tmp:
        tmp.write_text(json.dumps({"scenarios": known_scenarios, "policies": known_policies}, indent=1))
    write_records(cache, records)  # what is kept (drops a torn last line and repeated lines too)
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
                append_record(cache, record)
                records.append(record)
                if paths is not None and flown is not None:
                    paths[(record.policy, record.scenario)] = flown
                if progress:
                    progress(len(finished), len(jobs), record.policy)

            runner.map(run_episode_job, jobs, on_result=keep)
    records = canonical_order(records, specs, entries)
    write_records(cache, records)
    return [r for r in records if r.scenario in scenarios]


def canonical_order(
    records: Sequence[EpisodeRecord], specs: Sequence[PolicySpec], entries: Sequence[SuiteEntry]
) -> list[EpisodeRecord]:
    """The records by spec, then by scenario in suite order (cached records of policies not in ``specs`` last,
    in the order they were found; scenarios outside ``entries`` after the suite's, by id)."""
    rank = {s.name: k for k, s in enumerate(specs)}
    for r in records:
        rank.setdefault(r.policy, len(rank))
    where = {e.id: k for k, e in enumerate(entries)}
    return sorted(records, key=lambda r: (rank[r.policy], where.get(r.scenario, len(where)), r.scenario))


def write_report(records: Sequence[EpisodeRecord], out_dir: Path, seed: int = 0) -> list[PolicySummary]:
    """Aggregate and write ``report.md`` / ``report.csv``; returns the summaries."""
    summaries = aggregate(records, seed=seed)
    write_tables(summaries, out_dir)
    return summaries


def clear_cache(out_dir: Path) -> None:
    """Remove the resumable record cache of ``out_dir`` (every policy's records; ``uav-compare --fresh`` instead
    recomputes only the policies it runs, ``run_comparison(..., fresh=True)``)."""
    for name in ("records.jsonl", "manifest.json"):
        with contextlib.suppress(FileNotFoundError):
            (out_dir / name).unlink()
