"""Train Stable-Baselines3 agents in the UAV envs from YAML hyperparameters (rl-baselines3-zoo style).

``train(config, out_dir)`` writes into ``out_dir``: ``config.yaml`` (the resolved config, seed and library
versions), ``learning_curve.csv`` (validation-suite return and success rate over training), checkpoints under
``checkpoints/`` (written atomically, the newest kept with the step count in ``state.json``) and the final
``model.zip``. ``resume=True`` continues from the newest checkpoint.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

import uav_env  # registers the env ids; its version goes into config.yaml
from uav_env.io.atomic import atomic_path

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
ENV_IDS = ("UAVTerrain-v0", "UAVTerrainDiscrete-v0")
SHAPINGS = ("isaa-field", "bestcost-field", "isaa-path", "eaco-path", "fluid-path")


def algorithms() -> dict[str, type[BaseAlgorithm]]:
    """The algorithm classes by name (imported here so that ``agents`` stays light to import)."""
    from sb3_contrib import MaskablePPO
    from stable_baselines3 import DQN, PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3, "dqn": DQN, "maskable_ppo": MaskablePPO}


def load_hyperparams(algo: str, env_id: str) -> dict[str, Any]:
    """The YAML hyperparameters of ``algo`` on ``env_id`` (``agents/configs/<algo>.yaml``)."""
    path = CONFIG_DIR / f"{algo}.yaml"
    if algo not in algorithms():
        raise ValueError(f"algo={algo!r} is not one of {sorted(algorithms())}")
    table = yaml.safe_load(path.read_text())
    if env_id not in table:
        raise ValueError(f"{path.name} has no hyperparameters for env {env_id!r}; it has {sorted(table)}")
    return dict(table[env_id])


@dataclass(frozen=True)
class TrainConfig:
    """A training run.

    Attributes:
        algo: "ppo", "sac", "td3", "dqn" or "maskable_ppo".
        env_id: "UAVTerrain-v0" or "UAVTerrainDiscrete-v0".
        timesteps: total env steps.
        seed: seeds the model, the envs (seed + rank) and everything random in the run.
        env_kwargs: options passed to ``gym.make`` (e.g. ``{"scenario": "random"}``).
        shaping: potential-based shaping: None, "isaa-field", "isaa-path", "eaco-path" or "fluid-path".
        bc: pre-train by behaviour cloning on this planner's demonstrations (None: no).
        bc_episodes: demonstration episodes for ``bc`` (and per DAgger round).
        dagger_rounds: rounds of DAgger after cloning the demonstrations (0: plain behaviour cloning).
        eval_freq: timesteps between validation-suite evaluations (0: only at the end).
        eval_scenarios: scenarios of the validation suite used.
        checkpoint_freq: timesteps between checkpoints.
        hyperparams: YAML overrides merged over ``agents/configs/<algo>.yaml``.
    """

    algo: str
    env_id: str
    timesteps: int
    seed: int = 0
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    shaping: str | None = None
    bc: str | None = None
    bc_episodes: int = 20
    dagger_rounds: int = 0
    eval_freq: int = 10_000
    eval_scenarios: int = 5
    checkpoint_freq: int = 10_000
    hyperparams: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.env_id not in ENV_IDS:
            raise ValueError(f"env_id={self.env_id!r} is not one of {list(ENV_IDS)}")
        discrete_only, continuous_only = {"dqn", "maskable_ppo"}, {"sac", "td3"}
        if self.algo in discrete_only and self.env_id != "UAVTerrainDiscrete-v0":
            raise ValueError(f"algo={self.algo!r} needs discrete actions: use env_id='UAVTerrainDiscrete-v0'")
        if self.algo in continuous_only and self.env_id != "UAVTerrain-v0":
            raise ValueError(f"algo={self.algo!r} needs continuous actions: use env_id='UAVTerrain-v0'")
        if self.shaping is not None and self.shaping not in SHAPINGS:
            raise ValueError(f"shaping={self.shaping!r} is not one of {[None, *SHAPINGS]}")
        for name in ("timesteps", "eval_scenarios", "checkpoint_freq", "bc_episodes"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"{name}={v!r} must be an integer >= 1")
        if not (isinstance(self.dagger_rounds, int) and self.dagger_rounds >= 0):
            raise ValueError(f"dagger_rounds={self.dagger_rounds!r} must be an integer >= 0")
        if self.dagger_rounds and self.bc is None:
            raise ValueError(f"dagger_rounds={self.dagger_rounds} needs bc (the expert planner)")
        if not (isinstance(self.eval_freq, int) and self.eval_freq >= 0):
            raise ValueError(f"eval_freq={self.eval_freq!r} must be an integer >= 0")

    def resolved(self) -> dict[str, Any]:
        """The YAML hyperparameters with this run's overrides applied."""
        return {**load_hyperparams(self.algo, self.env_id), **self.hyperparams}


def env_factory(cfg: TrainConfig, rank: int) -> Callable[[], gym.Env]:
    """A thunk making env ``rank`` of the run (with its shaping wrapper), for SB3's vec envs."""
    gamma = float(cfg.resolved().get("gamma", 0.99))  # the agent's discount, read once

    def make() -> gym.Env:
        from stable_baselines3.common.monitor import Monitor

        env = gym.make(cfg.env_id, **cfg.env_kwargs)
        if cfg.shaping is not None:
            from agents.shaping import shaping_wrapper

            env = shaping_wrapper(env, cfg.shaping, gamma=gamma)
        return Monitor(env)

    return make


def build_vec_env(cfg: TrainConfig) -> VecEnv:
    """``n_envs`` envs in a DummyVecEnv, env k seeded with ``seed + k``."""
    n = int(cfg.resolved().get("n_envs", 1))
    venv = DummyVecEnv([env_factory(cfg, k) for k in range(n)])
    venv.seed(cfg.seed)
    return venv


def build_model(cfg: TrainConfig, venv: VecEnv) -> BaseAlgorithm:
    """The SB3 model of the run on ``venv``."""
    hp = cfg.resolved()
    hp.pop("n_envs", None)
    policy = hp.pop("policy", "MlpPolicy")
    noise = hp.pop("action_noise", None)
    if noise:
        dim = venv.action_space.shape[0]
        hp["action_noise"] = NormalActionNoise(np.zeros(dim), float(noise["normal"]) * np.ones(dim))
    return algorithms()[cfg.algo](policy, venv, seed=cfg.seed, verbose=0, device="cpu", **hp)


class ValidationCallback(BaseCallback):
    """Evaluates the model on the first scenarios of the validation suite every ``eval_freq`` steps, appends
    (timesteps, mean return, success rate) to the learning curve, and writes checkpoints atomically."""

    def __init__(self, cfg: TrainConfig, out_dir: Path, curve: list[dict[str, float]]) -> None:
        super().__init__()
        self.cfg, self.out_dir, self.curve = cfg, out_dir, curve
        self._next_eval = cfg.eval_freq or math.inf
        self._next_ckpt = cfg.checkpoint_freq
        self.best: tuple[float, float] | None = None
        self._entries: list | None = None  # the validation scenarios, drawn once per run

    def _on_training_start(self) -> None:
        done = self.model.num_timesteps
        while self._next_eval <= done:
            self._next_eval += self.cfg.eval_freq
        while self._next_ckpt <= done:
            self._next_ckpt += self.cfg.checkpoint_freq

    def _on_step(self) -> bool:
        steps = self.model.num_timesteps
        if steps >= self._next_eval:
            self._next_eval += self.cfg.eval_freq
            self.evaluate()
        if steps >= self._next_ckpt:
            self._next_ckpt += self.cfg.checkpoint_freq
            save_checkpoint(self.model, self.out_dir, self.curve)
        return True

    def evaluate(self) -> None:
        from agents.evaluate import evaluate_policy_on_suite
        from agents.suites import suite

        if self._entries is None:
            self._entries = suite("validation", n=self.cfg.eval_scenarios)
        records = evaluate_policy_on_suite(
            self.model, "model", self._entries, self.cfg.env_id, env_kwargs=_eval_kwargs(self.cfg)
        )
        row = {
            "timesteps": float(self.model.num_timesteps),
            "mean_return": float(np.mean([r.episode_return for r in records])),
            "success_rate": float(np.mean([r.success for r in records])),
        }
        self.curve.append(row)
        write_curve(self.out_dir, self.curve)
        score = (row["success_rate"], row["mean_return"])
        if self.best is None or score > self.best:  # the best validation model so far, as rl-zoo keeps it
            self.best = score
            with atomic_path(self.out_dir / "best_model.zip") as tmp, open(tmp, "wb") as f:
                self.model.save(f)


class TqdmCallback(BaseCallback):
    """A tqdm progress bar over the run's timesteps (SB3's own bar needs ``rich``)."""

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self.bar: Any = None

    def _on_training_start(self) -> None:
        from tqdm import tqdm

        self.bar = tqdm(total=self.total, initial=self.model.num_timesteps, unit="step", desc="train")

    def _on_step(self) -> bool:
        self.bar.update(self.model.num_timesteps - self.bar.n)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


def _eval_kwargs(cfg: TrainConfig) -> dict[str, Any]:
    return {k: v for k, v in cfg.env_kwargs.items() if k != "scenario"}


def write_curve(out_dir: Path, curve: list[dict[str, float]]) -> None:
    """``learning_curve.csv``, rewritten atomically."""
    with atomic_path(out_dir / "learning_curve.csv") as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["timesteps", "mean_return", "success_rate"])
        w.writeheader()
        w.writerows(curve)


def save_checkpoint(model: BaseAlgorithm, out_dir: Path, curve: list[dict[str, float]]) -> Path:
    """Write ``checkpoints/step_<n>.zip`` (and the replay buffer of off-policy algorithms) atomically, then
    ``state.json`` naming it; older checkpoints are removed."""
    ckpt_dir = out_dir / "checkpoints"
    path = ckpt_dir / f"step_{model.num_timesteps:09d}.zip"
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        model.save(f)
    buffer = None
    if getattr(model, "replay_buffer", None) is not None:
        buffer = path.with_suffix(".buffer.pkl")
        with atomic_path(buffer) as tmp:
            model.save_replay_buffer(tmp)
    state = {"checkpoint": path.name, "timesteps": model.num_timesteps, "buffer": buffer.name if buffer else None}
    with atomic_path(out_dir / "state.json") as tmp:
        tmp.write_text(json.dumps(state))
    for old in ckpt_dir.glob("step_*"):
        if old.name not in (path.name, state["buffer"]):
            old.unlink()
    return path


def train(cfg: TrainConfig, out_dir: str | Path, resume: bool = False, progress_bar: bool = False) -> Path:
    """Run (or continue) a training run; returns the path of the final ``model.zip``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if resume:
        saved = yaml.safe_load((out / "config.yaml").read_text())
        cfg = replace(TrainConfig(**saved["config"]), timesteps=cfg.timesteps)
    venv = build_vec_env(cfg)
    curve: list[dict[str, float]] = []
    state_file = out / "state.json"
    if resume and state_file.is_file():
        state = json.loads(state_file.read_text())
        model = algorithms()[cfg.algo].load(out / "checkpoints" / state["checkpoint"], env=venv, device="cpu")
        if state.get("buffer"):
            model.load_replay_buffer(out / "checkpoints" / state["buffer"])
        if (out / "learning_curve.csv").is_file():
            with open(out / "learning_curve.csv") as f:
                curve = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    callback = ValidationCallback(cfg, out, curve)
    if not (resume and state_file.is_file()):
        model = build_model(cfg, venv)
        write_config(cfg, out)
        if cfg.bc is not None:
            from agents.bc import pretrain_from_planner

            log = pretrain_from_planner(model, cfg, planner=cfg.bc)
            with atomic_path(out / "bc.json") as tmp:
                tmp.write_text(json.dumps([asdict(r) for r in log], indent=1))
        if cfg.eval_freq:  # the curve starts before any RL step (what cloning alone achieves)
            callback.init_callback(model)
            callback.evaluate()
    remaining = cfg.timesteps - model.num_timesteps
    if remaining > 0:
        callbacks: list[BaseCallback] = [callback] + ([TqdmCallback(cfg.timesteps)] if progress_bar else [])
        model.learn(remaining, callback=callbacks, reset_num_timesteps=False)
    if not curve or curve[-1]["timesteps"] < model.num_timesteps:
        callback.evaluate()
    save_checkpoint(model, out, curve)
    final = out / "model.zip"
    with atomic_path(final) as tmp, open(tmp, "wb") as f:
        model.save(f)
    venv.close()
    return final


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


def write_config(cfg: TrainConfig, out: Path) -> None:
    """``config.yaml``: the run's config, its resolved hyperparameters and the library versions."""
    import gymnasium
    import stable_baselines3
    import torch

    record = {
        "config": asdict(cfg),
        "resolved_hyperparams": cfg.resolved(),
        "versions": {
            "stable_baselines3": stable_baselines3.__version__, "gymnasium": gymnasium.__version__,
            "torch": str(torch.__version__), "numpy": np.__version__, "uav_env": uav_env.__version__,
        },
    }  # fmt: skip
    with atomic_path(out / "config.yaml") as tmp:
        tmp.write_text(yaml.safe_dump(record, sort_keys=False))
