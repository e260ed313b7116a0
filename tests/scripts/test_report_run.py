"""scripts/report_run.py: a run's page quotes its config (the cloning's expert when set) and its curve."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import yaml

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "report_run.py"


def _module():
    spec = importlib.util.spec_from_file_location("report_run", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)  # type: ignore[union-attr]
    return mod


def _run(tmp_path: Path, **conf) -> Path:
    config = {"algo": "ppo", "env_id": "UAVTerrain-v0", "seed": 3, "bc": "isaa", "bc_episodes": 60}
    config.update(dagger_rounds=5, eval_scenarios=21, **conf)
    (tmp_path / "config.yaml").write_text(yaml.safe_dump({"config": config, "resolved_hyperparams": {"n_envs": 4}}))
    (tmp_path / "learning_curve.csv").write_text(
        "timesteps,wall_s,mean_return,success_rate\n0.0,10.5,-101.4,0.14\n409600.0,50.0,-90.0,0.81\n"
    )
    return tmp_path


def test_the_page_names_the_expert_and_quotes_the_curve(tmp_path) -> None:
    mod = _module()
    page = mod.curve_markdown(_run(tmp_path, bc_expert="cost-to-go"), "A run", "uav-train ...")
    assert "bc `isaa` (60 episodes, 5 DAgger rounds, expert `cost-to-go`)" in page
    assert "| 409,600 | 50.0 | 0.81 | -90.0 |" in page and page.startswith("# A run\n")
    plain = mod.curve_markdown(_run(tmp_path), "A run", None)
    assert "bc `isaa` (60 episodes, 5 DAgger rounds), " in plain and "Trained by" not in plain


def test_a_shield_mix_page_shows_both_ways_it_flies(tmp_path) -> None:
    mod = _module()
    run = _run(tmp_path)
    (run / "learning_curve.csv").write_text(
        "timesteps,wall_s,mean_return,success_rate,success_plain,success_shielded\n0.0,5.0,-50.0,0.75,0.6,0.9\n"
    )
    page = mod.curve_markdown(run, "A mix", None)
    assert "| env steps | wall time (s) | validation success | mean return | plain | shielded |" in page
    assert "| 0 | 5.0 | 0.75 | -50.0 | 0.60 | 0.90 |" in page and "flown plain and shielded" in page
    assert "| plain |" not in mod.curve_markdown(_run(tmp_path), "One", None)


def test_an_anchored_run_page_shows_the_anchor_distance(tmp_path) -> None:
    mod = _module()
    run = _run(tmp_path)
    (run / "learning_curve.csv").write_text(
        "timesteps,wall_s,mean_return,success_rate,success_plain,success_shielded,anchor_mse\n"
        "0.0,5.0,-50.0,0.75,0.6,0.9,\n409600.0,40.0,-45.0,0.8,0.7,0.9,0.00125\n"
    )
    page = mod.curve_markdown(run, "Anchored", None)
    assert "| mean return | plain | shielded | anchor |" in page and "|---:|---:|---:|---:|---:|---:|---:|" in page
    assert "| 0 | 5.0 | 0.75 | -50.0 | 0.60 | 0.90 | - |" in page
    assert "| 409,600 | 40.0 | 0.80 | -45.0 | 0.70 | 0.90 | 1.25e-03 |" in page
