"""Aggregate per-episode records into the comparison table: success rate with a 95 % bootstrap CI, the IQM of the
normalised score (random = 0, ISAA = 1 on the same scenario) with a stratified bootstrap CI (rliable's way,
through ``scipy.stats.bootstrap`` with one sample per scenario, so each scenario is resampled on its own; with a
single episode per scenario the episodes are resampled as one pool), and
means of the path metrics and times. Written as Markdown and CSV (atomically)."""

from __future__ import annotations

import csv
import inspect
import math
import zlib
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np
from scipy import stats

from agents.benchmark.records import EpisodeRecord
from uav_env.io.atomic import atomic_path

_RNG_KW = "rng" if "rng" in inspect.signature(stats.bootstrap).parameters else "random_state"


@dataclass(frozen=True)
class PolicySummary:
    """One row of the report (NaN where a quantity is undefined, e.g. no successful episode)."""

    policy: str
    episodes: int
    success_rate: float
    success_lo: float
    success_hi: float
    score_iqm: float
    score_lo: float
    score_hi: float
    cost_ratio_isaa: float
    length_km: float
    max_climb_deg: float
    threat_exposure: float
    min_clearance_m: float
    decision_ms: float
    planning_s: float
    flight_s: float = math.nan
    energy_kj: float = math.nan


def iqm(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """Interquartile mean: the mean of the middle 50 % (``scipy.stats.trim_mean`` with 25 % cut each side)."""
    return stats.trim_mean(x, 0.25, axis=axis)


def normalised_scores(records: Sequence[EpisodeRecord], low: str = "random", high: str = "isaa") -> dict[int, float]:
    """Score of each record (by index): (return - R_low) / (R_high - R_low) with R the mean return of the policies
    ``low`` and ``high`` on the same scenario; NaN where either is missing or they tie."""
    ref: dict[tuple[str, str], list[float]] = defaultdict(list)
    for r in records:
        if r.policy in (low, high):
            ref[(r.policy, r.scenario)].append(r.episode_return)
    out = {}
    for k, r in enumerate(records):
        lo, hi = ref.get((low, r.scenario)), ref.get((high, r.scenario))
        if not lo or not hi or math.isclose(np.mean(hi), np.mean(lo)):
            out[k] = math.nan
        else:
            out[k] = (r.episode_return - np.mean(lo)) / (np.mean(hi) - np.mean(lo))
    return out


def _ci(samples: Sequence[np.ndarray], statistic, rng: np.random.Generator, n_boot: int) -> tuple[float, float, float]:
    """(point, low, high) of ``statistic`` over the concatenated samples, 95 % percentile bootstrap that
    resamples each sample on its own (stratified). With fewer than two episodes in some scenario a stratum has
    nothing to resample, so the scenarios themselves become the resampling unit (one pooled sample)."""
    samples = [np.asarray(s, dtype=float) for s in samples if len(s)]
    if not samples:
        return math.nan, math.nan, math.nan
    if min(len(s) for s in samples) < 2:
        samples = [np.concatenate(samples)]
    point = float(statistic(np.concatenate(samples)))
    if sum(len(s) for s in samples) < 2 or np.ptp(np.concatenate(samples)) == 0:
        return point, point, point

    def stat(*parts: np.ndarray, axis: int = -1) -> np.ndarray:
        return statistic(np.concatenate(parts, axis=axis), axis=axis)

    res = stats.bootstrap(
        tuple(samples), stat, n_resamples=n_boot, method="percentile", vectorized=True, **{_RNG_KW: rng}
    )
    return point, float(res.confidence_interval.low), float(res.confidence_interval.high)


def _mean(values: Sequence[float]) -> float:
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    return float(v.mean()) if v.size else math.nan


def aggregate(records: Sequence[EpisodeRecord], n_boot: int = 2000, seed: int = 0) -> list[PolicySummary]:
    """One summary per policy, in order of first appearance; path metrics are means over successful episodes.
    Each policy's bootstrap draws from its own generator (``seed`` and the policy's name), so its intervals do not
    depend on which other policies are in the table."""
    if not records:
        raise ValueError("records is empty: nothing to aggregate")
    scores = normalised_scores(records)
    by_policy: dict[str, list[int]] = defaultdict(list)
    for k, r in enumerate(records):
        by_policy[r.policy].append(k)
    out = []
    for policy, idx in by_policy.items():
        rng = np.random.default_rng([seed, zlib.crc32(policy.encode())])
        recs = [records[k] for k in idx]
        strata: dict[str, list[float]] = defaultdict(list)
        success: dict[str, list[float]] = defaultdict(list)
        for k in idx:
            success[records[k].scenario].append(float(records[k].success))
            if math.isfinite(scores[k]):
                strata[records[k].scenario].append(scores[k])
        sr = _ci([np.asarray(v) for v in success.values()], np.mean, rng, n_boot)
        sc = _ci([np.asarray(v) for v in strata.values()], iqm, rng, n_boot)
        ok = [r for r in recs if r.success]
        out.append(
            PolicySummary(
                policy=policy,
                episodes=len(recs),
                success_rate=sr[0],
                success_lo=sr[1],
                success_hi=sr[2],
                score_iqm=sc[0],
                score_lo=sc[1],
                score_hi=sc[2],
                cost_ratio_isaa=_mean([r.cost_ratio_isaa for r in ok]),
                length_km=_mean([r.length_m / 1000 for r in ok]),
                max_climb_deg=_mean([r.max_climb_deg for r in ok]),
                threat_exposure=_mean([r.threat_exposure for r in ok]),
                min_clearance_m=_mean([r.min_clearance_m for r in ok]),
                decision_ms=_mean([1000 * r.decision_s for r in recs]),
                planning_s=_mean([r.planning_s for r in recs]),
                flight_s=_mean([r.duration_s for r in ok]),
                energy_kj=_mean([r.energy_j / 1000 for r in ok]),
            )
        )
    return out


def to_markdown(summaries: Sequence[PolicySummary]) -> str:
    """The comparison table in Markdown."""
    head = (
        "| policy | episodes | success (95 % CI) | score IQM (95 % CI) | cost / ISAA | length km | max climb deg "
        "| threat exposure | min clearance m | flight s | energy kJ | decision ms | planning s |"
    )
    lines = [head, "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for s in summaries:
        lines.append(
            f"| {s.policy} | {s.episodes} | {s.success_rate:.2f} [{s.success_lo:.2f}, {s.success_hi:.2f}] "
            f"| {s.score_iqm:.2f} [{s.score_lo:.2f}, {s.score_hi:.2f}] | {s.cost_ratio_isaa:.3f} | {s.length_km:.2f} "
            f"| {s.max_climb_deg:.1f} | {s.threat_exposure:.0f} | {s.min_clearance_m:.0f} | {s.flight_s:.1f} "
            f"| {s.energy_kj:.1f} | {s.decision_ms:.3f} | {s.planning_s:.3f} |"
        )
    return "\n".join(lines)


def success_by_group(
    records: Sequence[EpisodeRecord], group_of: dict[str, str], groups: Sequence[str], n_boot: int = 2000
) -> str:
    """A Markdown table of each policy's success rate (95 % bootstrap CI) in each group of scenarios (``group_of``:
    scenario id -> group label, ``groups`` their order; e.g. the mean wind speed's bins), with its episode count."""
    by: dict[tuple[str, str], list[float]] = defaultdict(list)
    policies: list[str] = []
    for r in records:
        if r.scenario in group_of:
            by[(r.policy, group_of[r.scenario])].append(float(r.success))
            if r.policy not in policies:
                policies.append(r.policy)
    lines = ["| policy | " + " | ".join(groups) + " |", "|---|" + "---|" * len(groups)]
    for p in policies:
        cells = []
        for g in groups:
            v = by.get((p, g), [])
            if not v:
                cells.append("-")
                continue
            rng = np.random.default_rng([0, zlib.crc32(f"{p} {g}".encode())])
            mean, lo, hi = _ci([np.asarray([x]) for x in v], np.mean, rng, n_boot)
            cells.append(f"{mean:.2f} [{lo:.2f}, {hi:.2f}] (n={len(v)})")
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def paired_savings(
    records: Sequence[EpisodeRecord], pairs: Sequence[tuple[str, str]], group_of: dict[str, str], groups: Sequence[str]
) -> str:
    """A Markdown table of paired flight times and energies: for each (policy, baseline) pair (a wind-aware planner
    and its wind-blind self, an agent and the replanning planner), over the scenarios of each group where both
    succeed, the mean flight time (s) and energy (kJ) of each and the share of the baseline's the policy saves
    (negative: it spends more; ``n`` the scenarios both succeed on)."""
    by = {(r.policy, r.scenario): r for r in records}
    lines = ["| policy vs baseline | wind | n | flight s | saved | energy kJ | saved |"]
    lines.append("|---|---|---:|---:|---:|---:|---:|")
    for aware, blind in pairs:
        for g in [*groups, "all"]:
            ids = [s for s, grp in group_of.items() if g in ("all", grp)]
            both = [(by[(aware, s)], by[(blind, s)]) for s in ids if (aware, s) in by and (blind, s) in by]
            both = [(a, b) for a, b in both if a.success and b.success]
            if not both:
                continue
            ta, tb = (float(np.mean([x.duration_s for x in side])) for side in zip(*both, strict=True))
            ea, eb = (float(np.mean([x.energy_j for x in side])) / 1000 for side in zip(*both, strict=True))
            lines.append(
                f"| {aware} vs {blind} | {g} | {len(both)} | {ta:.1f} vs {tb:.1f} | {1 - ta / tb:+.1%} "
                f"| {ea:.1f} vs {eb:.1f} | {1 - ea / eb:+.1%} |"
            )
    return "\n".join(lines)


def against_baseline(records: Sequence[EpisodeRecord], baseline: str, n_boot: int = 2000) -> str:
    """A Markdown table of every policy against ``baseline`` on the same scenarios (records pooled over several
    runs need distinct scenario ids): its successes (with a 95 % bootstrap CI of the rate) and their share of the
    baseline's, and over the scenarios both succeed on the ratio of their mean flight times (``duration_s``) and
    the mean of the per-scenario ratios with its 95 % bootstrap CI. Raises ValueError when ``baseline`` has no
    records."""
    by = {(r.policy, r.scenario): r for r in records}
    scenarios = sorted({r.scenario for r in records if r.policy == baseline})
    if not scenarios:
        raise ValueError(f"baseline={baseline!r} has no records; policies: {sorted({r.policy for r in records})}")
    base_ok = sum(by[(baseline, s)].success for s in scenarios)
    lines = [
        f"| policy | success (95 % CI) | of {baseline}'s | both succeed | flight time / {baseline}'s | "
        "per-scenario ratio (95 % CI) |",
        "|---|---|---:|---:|---:|---|",
    ]
    policies = list(dict.fromkeys(r.policy for r in records))
    for p in policies:
        mine = [by[(p, s)] for s in scenarios if (p, s) in by]
        ok = [float(r.success) for r in mine]
        rng = np.random.default_rng([1, zlib.crc32(p.encode())])
        rate, lo, hi = _ci([np.asarray([x]) for x in ok], np.mean, rng, n_boot)
        both = [(by[(p, s)], by[(baseline, s)]) for s in scenarios if (p, s) in by]
        both = [(a, b) for a, b in both if a.success and b.success]
        share = f"{sum(ok) / base_ok:.0%}" if base_ok else "-"
        cells = [f"{int(sum(ok))}/{len(ok)}: {rate:.2f} [{lo:.2f}, {hi:.2f}]", share, str(len(both))]
        if both:
            ta = np.array([a.duration_s for a, _ in both], dtype=float)
            tb = np.array([b.duration_s for _, b in both], dtype=float)
            ratio = ta / tb
            mean, rlo, rhi = _ci([np.asarray([x]) for x in ratio], np.mean, rng, n_boot)
            cells += [f"{ta.mean() / tb.mean():.3f}", f"{mean:.3f} [{rlo:.3f}, {rhi:.3f}]"]
        else:
            cells += ["-", "-"]
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_tables(summaries: Sequence[PolicySummary], out_dir: Path) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.csv`` into ``out_dir`` atomically; returns their paths."""
    md, cs = Path(out_dir) / "report.md", Path(out_dir) / "report.csv"
    with atomic_path(md) as tmp:
        tmp.write_text(to_markdown(summaries) + "\n")
    with atomic_path(cs) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=[x.name for x in fields(PolicySummary)])
        writer.writeheader()
        for s in summaries:
            writer.writerow(asdict(s))
    return md, cs
