"""scripts/heldout_table.py: the long, wide and relief-bucket tables of uav-compare directories."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from tests.scripts import load_script


@pytest.fixture(scope="module")
def ht():
    return load_script("heldout_table")


def _compare_dir(root: Path, name: str, reliefs: list[int], wins: dict[str, list[bool]]) -> Path:
    """A uav-compare directory: windows of the given reliefs (m), each policy's successes on them."""
    d = root / name
    d.mkdir()
    scenarios = {
        f"test/{k:03d}": f"scenario 'test/{k:03d}': 10 x 10 km, terrain 100-{100 + r} m (x)\n"
        for k, r in enumerate(reliefs)
    }
    (d / "manifest.json").write_text(json.dumps({"scenarios": scenarios, "policies": {}}))
    lines = []
    for policy, ok in wins.items():
        for sid, s in zip(scenarios, ok, strict=True):
            lines.append(json.dumps({"policy": policy, "scenario": sid, "success": s}))
    (d / "records.jsonl").write_text("\n".join(lines) + "\n")
    with open(d / "report.csv", "w", newline="") as f:
        w = csv.DictWriter(f, ["policy", "episodes", "success_rate", "success_lo", "success_hi", "cost_ratio_isaa"])
        w.writeheader()
        for policy, ok in wins.items():
            rate = sum(ok) / len(ok)
            w.writerow(
                {
                    "policy": policy,
                    "episodes": len(ok),
                    "success_rate": rate,
                    "success_lo": 0.0,
                    "success_hi": 1.0,
                    "cost_ratio_isaa": 1.05 if policy != "isaa" else 1.0,
                }
            )
    return d


def test_wide_and_relief_tables(ht, tmp_path: Path) -> None:
    a = _compare_dir(tmp_path, "a", [300, 900, 2000], {"isaa": [True, True, True], "agent": [True, False, False]})
    b = _compare_dir(tmp_path, "b", [500, 1600], {"isaa": [True, False], "agent": [True, True]})
    runs = [("A", a), ("B", b)]
    wide = ht.wide_table(runs, ["isaa", "agent", "nobody"])
    assert wide[0] == "| policy | A | B |"
    assert wide[2:] == [
        "| isaa | 1.00 at 1.00x | 0.50 at 1.00x |",
        "| agent | 0.33 at 1.05x | 1.00 at 1.05x |",
        "| nobody | - | - |",
    ]
    relief = ht.relief_table(runs, [800, 1500], ["isaa", "agent"])
    assert relief[0] == "| policy | < 800 m (2) | 800-1500 m (1) | >= 1500 m (2) |"
    assert relief[2:] == ["| isaa | 1.00 | 1.00 | 0.50 |", "| agent | 1.00 | 0.00 | 0.50 |"]
    (a / "manifest.json").write_text(json.dumps({"scenarios": {"x": "no terrain here"}, "policies": {}}))
    with pytest.raises(ValueError, match="scenario 'x' has no 'terrain LOW-HIGH m' in its summary"):
        ht.window_relief_m(a)
