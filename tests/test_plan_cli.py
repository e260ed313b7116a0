"""The ``uav-plan`` command: metrics table, figure, JSON and clear errors."""

import json

import pytest

from planners.cli import main, parse_params


def test_uav_plan_prints_metrics_and_writes_figure_and_json(tmp_path, capsys):
    png, js = tmp_path / "plan.png", tmp_path / "plan.json"
    rc = main(["--scenario", "eaco-simple", "--planner", "isaa", "--param", "smoothing=natural",
               "--out", str(png), "--json", str(js)])  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 0
    assert "isaa on eaco-simple (seed 0)" in out and "feasible          True" in out
    assert "smoothing         natural, ok=True" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 50_000
    record = json.loads(js.read_text())
    assert record["success"] and record["params"] == {"smoothing": "natural"}
    assert record["metrics"]["feasible"] and len(record["path"]) == record["metrics"]["n_waypoints"]
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temporaries


def test_uav_plan_errors(tmp_path, capsys):
    assert main(["--scenario", "eaco-simple", "--planner", "astar", "--param", "heuristic=manhattan"]) == 2
    assert "heuristic='manhattan' is not one of ['bestcost', 'euclidean', 'zero']" in capsys.readouterr().err
    assert main(["--scenario", "eaco-simple", "--planner", "astar", "--convergence", str(tmp_path / "c.png")]) == 2
    assert "records no convergence history" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--planner", "rrt"])
    with pytest.raises(ValueError, match=r"--param 'tension' must look like key=value; parameters of isaa: \["):
        parse_params(["tension"], "isaa")
    assert parse_params(["tension=0.5", "heuristic=zero", "cell_m=None"], "isaa") == {
        "tension": 0.5, "heuristic": "zero", "cell_m": None,
    }  # fmt: skip
