"""kill -9 in the middle of a native-layout run, then --resume, gives the same weights and learning curve as the
uninterrupted run: checkpoints are taken at rollout boundaries after the update and carry the run's state."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ARGS = [
    "--algo",
    "ppo",
    "--env",
    "UAVTerrain-v0",
    "--shaping",
    "bestcost-field",
    "--timesteps",
    "1536",
    "--seed",
    "4",
    "--eval-freq",
    "512",
    "--eval-scenarios",
    "2",
    "--checkpoint-freq",
    "256",
    "--no-progress",
    "--hyper",
    "n_envs=4",
    "--hyper",
    "n_steps=32",
    "--hyper",
    "batch_size=64",
    "--hyper",
    "n_epochs=1",
    "--hyper",
    "pool_size=3",
    "--hyper",
    "pool_refresh=1",
    "--env-kwarg",
    "max_steps=25",
    "--env-kwarg",
    "generator={'size_m': (4000.0, 4000.0)}",
]


def _uav_train(out: Path, env: dict[str, str], *extra: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "agents.training.cli", *ARGS, "--out", str(out), *extra]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _weights(run: Path) -> np.ndarray:
    from agents.loader import algorithms

    model = algorithms()["ppo"].load(run / "model.zip", device="cpu")
    return np.concatenate([p.detach().numpy().ravel() for p in model.policy.parameters()])


def _curve(run: Path) -> list[list[str]]:
    rows = (run / "learning_curve.csv").read_text().splitlines()
    return [[v for i, v in enumerate(r.split(",")) if i != 1] for r in rows]  # without wall_s


def test_kill_9_and_resume_equals_an_uninterrupted_run(tmp_path: Path) -> None:
    env = {**os.environ, "UAV_POOL_CACHE": str(tmp_path / "pools")}
    whole = _uav_train(tmp_path / "whole", env)
    assert whole.wait(timeout=300) == 0, whole.stderr.read() if whole.stderr else ""
    cut = _uav_train(tmp_path / "cut", env)
    state = tmp_path / "cut" / "state.json"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and cut.poll() is None:
        if state.is_file() and json.loads(state.read_text() or "{}").get("timesteps", 0) >= 512:
            break
        time.sleep(0.05)
    assert cut.poll() is None, "the run ended before it could be killed"
    os.kill(cut.pid, signal.SIGKILL)
    cut.wait(timeout=30)
    assert not (tmp_path / "cut" / "model.zip").exists()
    resumed = _uav_train(tmp_path / "cut", env, "--resume")
    assert resumed.wait(timeout=300) == 0, resumed.stderr.read() if resumed.stderr else ""
    np.testing.assert_array_equal(_weights(tmp_path / "cut"), _weights(tmp_path / "whole"))
    assert _curve(tmp_path / "cut") == _curve(tmp_path / "whole")
