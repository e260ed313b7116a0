"""What a training run writes: the learning curve, checkpoints (atomically, the newest kept, named in
``state.json``), ``config.yaml`` (the resolved config and the library versions) and the export of a finished run
as a shipped agent's directory."""

from __future__ import annotations

import csv
import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from stable_baselines3.common.base_class import BaseAlgorithm

import uav_env  # its version goes into config.yaml
from agents import safe_store
from agents.training.config import TrainConfig
from agents.training.run_state import SUFFIX, write
from uav_env.io.atomic import atomic_path

CURVE_FIELDS = ["timesteps", "wall_s", "mean_return", "success_rate"]
MIX_CURVE_FIELDS = ["success_plain", "success_shielded"]  # a shield mix's validation: each way it flies
ANCHOR_CURVE_FIELDS = ["anchor_mse"]  # shield_anchor: the shielded actions' distance from the start policy's
PENALTY_CURVE_FIELDS = ["shield_flags_plain"]  # shield_penalty: the share of plain legs its test flagged


def write_curve(out_dir: Path, curve: list[dict[str, float]]) -> None:
    """``learning_curve.csv``, rewritten atomically."""
    with atomic_path(out_dir / "learning_curve.csv") as tmp, open(tmp, "w", newline="") as f:
        optional = MIX_CURVE_FIELDS + ANCHOR_CURVE_FIELDS + PENALTY_CURVE_FIELDS
        fields = CURVE_FIELDS + [k for k in optional if any(k in row for row in curve)]
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        w.writerows(curve)


def save_checkpoint(
    model: BaseAlgorithm,
    out_dir: Path,
    curve: list[dict[str, float]],
    wall_s: float = 0.0,
    run_state: dict[str, Any] | None = None,
) -> Path:
    """Write ``checkpoints/step_<n>.zip`` (and the replay buffer of off-policy algorithms, and the run state of
    an exact resume, ``agents.training.run_state``) atomically, then ``state.json`` naming them; older checkpoints are
    removed."""
    ckpt_dir = out_dir / "checkpoints"
    path = ckpt_dir / f"step_{model.num_timesteps:09d}.zip"
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        model.save(f)
    buffer = None
    if getattr(model, "replay_buffer", None) is not None:
        buffer = path.with_suffix(".buffer.npz")
        write_buffer(buffer, model.replay_buffer)
    run = None
    if run_state is not None:
        run = path.with_suffix(SUFFIX)
        write(run, run_state)
    state = {
        "checkpoint": path.name,
        "timesteps": model.num_timesteps,
        "buffer": buffer.name if buffer else None,
        "run_state": run.name if run else None,
        "wall_s": round(wall_s, 3),
    }
    with atomic_path(out_dir / "state.json") as tmp:
        tmp.write_text(json.dumps(state))
    for old in ckpt_dir.glob("step_*"):
        if old.name not in (path.name, state["buffer"], state["run_state"]):
            old.unlink()
    return path


def write_buffer(path: Path, buffer: Any) -> None:
    """An off-policy model's replay buffer as a safe store (its arrays and counters; no pickle, unlike SB3's
    ``save_replay_buffer``)."""
    plain = (np.ndarray, bool, int, float, np.generic)
    safe_store.write(path, {k: v for k, v in vars(buffer).items() if isinstance(v, plain)})


def read_buffer(path: Path, buffer: Any) -> None:
    """Put the replay buffer written by :func:`write_buffer` back into ``buffer`` (the model's, of the same
    shapes); ValueError naming the file when it is not one of its."""
    saved = safe_store.read(path)
    theirs = {k: getattr(v, "shape", None) for k, v in saved.items()} if isinstance(saved, dict) else None
    mine = {k: getattr(getattr(buffer, k, None), "shape", None) for k in (theirs or {})}
    if not theirs or theirs != mine:
        raise ValueError(f"{path}: not this run's replay buffer (its arrays {theirs}, the model's {mine})")
    for k, v in saved.items():
        setattr(buffer, k, v)


def export_run(run_dir: str | Path, dest: str | Path, which: str = "best") -> Path:
    """Copy what a shipped agent needs from a run directory into ``dest`` (e.g. ``agents/models/<name>``), each
    file atomically: ``model.zip`` (the best validation model when ``which="best"``, else the final one),
    ``config.yaml`` and ``learning_curve.csv``, plus ``export.json`` saying which model it is."""
    if which not in ("best", "final"):
        raise ValueError(f"which={which!r} is not one of ['best', 'final']")
    src, dst = Path(run_dir), Path(dest)
    model = src / ("best_model.zip" if which == "best" else "model.zip")
    for f in (model, src / "config.yaml", src / "learning_curve.csv"):
        if not f.is_file():
            raise ValueError(f"cannot export {src}: {f.name} is missing (has the run finished?)")
    pairs = [
        (model, "model.zip"),
        (src / "config.yaml", "config.yaml"),
        (src / "learning_curve.csv", "learning_curve.csv"),
    ]
    for f, name in pairs:
        with atomic_path(dst / name) as tmp:
            tmp.write_bytes(f.read_bytes())
    with atomic_path(dst / "export.json") as tmp:
        tmp.write_text(json.dumps({"model": which, "source": model.name}))
    return dst


def write_config(cfg: TrainConfig, out: Path, device: str | None = None) -> None:
    """``config.yaml``: the run's config, its resolved hyperparameters, the torch device it trains on
    (``device_used``: what ``device="auto"`` resolved to) and the library versions."""
    import gymnasium
    import stable_baselines3
    import torch

    record = {
        "config": asdict(cfg),
        "resolved_hyperparams": cfg.resolved(),
        "device_used": device or cfg.device,
        "versions": {
            "stable_baselines3": stable_baselines3.__version__,
            "gymnasium": gymnasium.__version__,
            "torch": str(torch.__version__),
            "numpy": np.__version__,
            "uav_env": uav_env.__version__,
        },
    }
    with atomic_path(out / "config.yaml") as tmp:
        tmp.write_text(yaml.safe_dump(record, sort_keys=False))
