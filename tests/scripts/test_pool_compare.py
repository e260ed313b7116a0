"""scripts/pool_compare.py: runs pooled against a baseline, each run's windows kept apart, ``--windows`` keeping a
range of each run's windows."""

from __future__ import annotations

from pathlib import Path

import pytest

from agents.benchmark.records import EpisodeRecord
from tests.scripts import load_script


@pytest.fixture(scope="module")
def pc():
    return load_script("pool_compare")


def _record(policy: str, k: int, success: bool, duration_s: float) -> EpisodeRecord:
    return EpisodeRecord(
        policy=policy,
        scenario=f"wind/{k:03d}",
        success=success,
        collision="" if success else "wind",
        episode_return=0.0,
        cost=1.0,
        cost_ratio_isaa=1.0,
        length_m=1000.0,
        max_climb_deg=10.0,
        threat_exposure=0.0,
        min_clearance_m=50.0,
        steps=10,
        decision_s=1e-4,
        planning_s=0.0,
        duration_s=duration_s,
        energy_j=1e5,
    )


def _run(root: Path, name: str, agent: list[tuple[bool, float]]) -> Path:
    """A uav-compare folder: the baseline succeeds in 100 s on every window, the agent as given."""
    d = root / name
    d.mkdir()
    lines = [_record("base", k, True, 100.0).to_json() for k in range(len(agent))]
    lines += [_record("agent", k, ok, t).to_json() for k, (ok, t) in enumerate(agent)]
    (d / "records.jsonl").write_text("\n".join(lines) + "\n")
    return d


def _row(text: str, policy: str) -> list[str]:
    rows = [r for r in text.splitlines() if r.startswith(f"| {policy} |")]
    assert len(rows) == 1, text
    return [c.strip() for c in rows[0].strip("|").split("|")]


def test_pooled_and_ranged(pc, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = _run(tmp_path, "a", [(True, 110.0), (False, 0.0), (True, 120.0), (True, 100.0)])
    b = _run(tmp_path, "b", [(True, 100.0), (True, 100.0), (False, 0.0), (True, 130.0)])
    out = tmp_path / "pooled.md"
    assert pc.main([str(a), str(b), "--baseline", "base", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("8 windows pooled over a, b\n")
    assert out.read_text() == text
    row = _row(text, "agent")
    assert row[1].startswith("6/8")
    assert row[3] == "6"  # both succeed
    assert float(row[4]) == pytest.approx((110 + 120 + 100 + 100 + 100 + 130) / 600, abs=1e-3)

    assert pc.main([str(a), str(b), "--baseline", "base", "--windows", "2:4"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("4 windows pooled over a, b (windows 2-3 of each)\n")
    row = _row(text, "agent")
    assert row[1].startswith("3/4")
    assert float(row[4]) == pytest.approx((120 + 100 + 130) / 300, abs=1e-3)


@pytest.mark.parametrize("bad", ["3", "a:b", "4:2", "-1:3", "2:2"])
def test_bad_windows_named(pc, tmp_path: Path, bad: str, capsys: pytest.CaptureFixture[str]) -> None:
    a = _run(tmp_path, "a", [(True, 100.0)])
    with pytest.raises(SystemExit) as exc:
        pc.main([str(a), "--baseline", "base", f"--windows={bad}"])
    assert exc.value.code == 2
    assert f"--windows must be START:STOP with 0 <= START < STOP, got {bad!r}" in capsys.readouterr().err


def test_range_past_the_run_is_an_error(pc, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = _run(tmp_path, "a", [(True, 100.0), (True, 100.0)])
    with pytest.raises(SystemExit):
        pc.main([str(a), "--baseline", "base", "--windows", "5:9"])
    assert "a: no records of windows 5:9" in capsys.readouterr().err
