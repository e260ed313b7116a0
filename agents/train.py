"""Train Stable-Baselines3 agents in the UAV envs from YAML hyperparameters (rl-baselines3-zoo style).

``train(config, out_dir)`` writes into ``out_dir``: ``config.yaml`` (the resolved config, seed and library
versions), ``learning_curve.csv`` (validation-suite return and success rate over training, against steps and wall
time), checkpoints under ``checkpoints/`` (written atomically at rollout boundaries, after the update, the newest
kept with the step count in ``state.json``) and the final ``model.zip``. ``resume=True`` continues from the newest
checkpoint.

Two layouts (``vec``): ``"native"`` (the default) steps ``n_envs`` envs in one compiled kernel call through
:class:`agents.sb3_vec.NativeVecEnv`, resets draw from a :class:`agents.pool.ScenarioPool` of random scenarios
refreshed between rollouts, and the field shapings run inside the kernel; ``"dummy"`` is the old layout, SB3's
``DummyVecEnv`` over single envs with Python shaping wrappers (needed for the ``*-path`` shapings).
"""

from __future__ import annotations

import csv
import inspect
import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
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
VEC_LAYOUTS = ("native", "dummy")
DEVICES = ("cpu", "cuda", "auto")
# YAML keys that configure the run, not the algorithm's constructor
RUN_KEYS = ("n_envs", "policy", "action_noise", "pool_size", "pool_refresh", "torch_threads")
CURVE_FIELDS = ["timesteps", "wall_s", "mean_return", "success_rate"]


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
        hyperparams: YAML overrides merged over ``agents/configs/<algo>.yaml`` (with the run keys ``n_envs``,
            ``pool_size``, ``pool_refresh`` (scenarios replaced between rollouts), ``torch_threads``).
        vec: ``"native"`` (the compiled vector env and a scenario pool) or ``"dummy"`` (DummyVecEnv, the old layout).
        device: torch device: ``"cpu"`` (the default for MLP policies), ``"cuda"`` or ``"auto"`` (CUDA if present).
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
    vec: str = "native"
    device: str = "cpu"

    def __post_init__(self) -> None:
        if self.vec not in VEC_LAYOUTS:
            raise ValueError(f"vec={self.vec!r} is not one of {list(VEC_LAYOUTS)}")
        if self.device not in DEVICES:
            raise ValueError(f"device={self.device!r} is not one of {list(DEVICES)}")
        if self.vec == "native" and self.shaping is not None and self.shaping.endswith("-path"):
            raise ValueError(
                f"shaping={self.shaping!r} is a Python wrapper (a path projection per step): use vec='dummy', or a "
                "field shaping ('bestcost-field', 'isaa-field') that runs inside the compiled step"
            )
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
        if self.algo in algorithms():
            check_hyperparams(self.algo, self.hyperparams)

    def resolved(self) -> dict[str, Any]:
        """The YAML hyperparameters with this run's overrides applied."""
        return {**load_hyperparams(self.algo, self.env_id), **self.hyperparams}


def check_hyperparams(algo: str, hyper: dict[str, Any]) -> None:
    """Raise ValueError naming a hyperparameter the algorithm does not take, or a value of the wrong kind (a string
    where the constructor's default is a number or a bool)."""
    sig = inspect.signature(algorithms()[algo].__init__)
    valid = sorted({*RUN_KEYS, *(n for n in sig.parameters if n not in ("self", "env", "policy", "_init_setup_model"))})
    for key, value in hyper.items():
        if key not in valid:
            raise ValueError(f"hyperparameter {key!r} is not one of {algo}'s: {valid}")
        default = sig.parameters[key].default if key in sig.parameters else None
        numeric = isinstance(default, int | float) and not isinstance(default, bool)
        if numeric and not (isinstance(value, int | float) and not isinstance(value, bool)):
            raise ValueError(f"hyperparameter {key}={value!r} must be a number (the default is {default!r})")
    for key in ("n_envs", "pool_size", "torch_threads"):
        v = hyper.get(key, 1)
        if not (isinstance(v, int) and not isinstance(v, bool) and v >= 1):
            raise ValueError(f"hyperparameter {key}={v!r} must be an integer >= 1")
    v = hyper.get("pool_refresh", 0)
    if not (isinstance(v, int) and not isinstance(v, bool) and v >= 0):
        raise ValueError(f"hyperparameter pool_refresh={v!r} must be an integer >= 0")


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


def build_vec_env(cfg: TrainConfig, pool: Any = None) -> VecEnv:
    """``n_envs`` envs, env k seeded with ``seed + k``: the native vector env over ``pool`` (or over the fixed
    scenario of ``env_kwargs``) for ``vec="native"``, else a DummyVecEnv of single envs."""
    hp = cfg.resolved()
    n = int(hp.get("n_envs", 1))
    if cfg.vec == "dummy":
        venv = DummyVecEnv([env_factory(cfg, k) for k in range(n)])
        venv.seed(cfg.seed)
        return venv
    from gymnasium.vector import AutoresetMode

    from agents.sb3_vec import NativeVecEnv
    from uav_env.envs.vector import UAVTerrainDiscreteVectorEnv, UAVTerrainVectorEnv

    kwargs = dict(cfg.env_kwargs)
    max_steps = int(kwargs.pop("max_steps", 1000))
    cls = UAVTerrainDiscreteVectorEnv if cfg.env_id == "UAVTerrainDiscrete-v0" else UAVTerrainVectorEnv
    gamma = float(hp.get("gamma", 0.99))
    extra: dict[str, Any] = {}
    if pool is not None:
        for key in ("scenario", "dem", "generator"):
            kwargs.pop(key, None)
        extra["pool"] = pool.world_pool
        extra["shape_rewards"] = cfg.shaping is not None
    elif cfg.shaping is not None:
        from agents.shaping import potential_arrays

        kind = cfg.shaping
        extra["potential"] = lambda s: potential_arrays(s, kind)
    v = cls(
        num_envs=n,
        max_episode_steps=max_steps,
        autoreset_mode=AutoresetMode.SAME_STEP,
        shaping_gamma=gamma,
        **extra,
        **kwargs,
    )
    venv = NativeVecEnv(v)
    venv.seed(cfg.seed)
    return venv


def build_pool(cfg: TrainConfig, progress: bool = False) -> Any:
    """The run's scenario pool (None when the env flies a fixed scenario or the layout is ``dummy``): ``pool_size``
    random scenarios over the run's DEMs, seeded by the run's seed, cached on disk."""
    from agents.pool import PoolConfig, ScenarioPool, default_cache_dir

    if cfg.vec != "native" or cfg.env_kwargs.get("scenario", "random") != "random":
        return None
    hp = cfg.resolved()
    dem = cfg.env_kwargs.get("dem", "jacksboro")
    dems = (dem,) if isinstance(dem, str | Path) else tuple(dem)
    pcfg = PoolConfig(
        size=int(hp.get("pool_size", 256)),
        seed=cfg.seed,
        dem=tuple(str(d) for d in dems),
        generator=dict(cfg.env_kwargs.get("generator", {})),
        shaping=cfg.shaping,
        discrete=cfg.env_id == "UAVTerrainDiscrete-v0",
        refresh=int(hp.get("pool_refresh", 0)),
        sensor=cfg.env_kwargs.get("field_sensor"),
    )
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=pcfg.size, unit="scenario", desc="pool")
    try:
        return ScenarioPool(pcfg, cache_dir=default_cache_dir(), progress=(lambda d, n: bar.update(1)) if bar else None)
    finally:
        if bar is not None:
            bar.close()


def resolve_device(device: str) -> str:
    """``"auto"``: CUDA where torch sees one, else the CPU."""
    if device != "auto":
        return device
    import torch

    return "cuda" if torch.cuda.is_available() else "cpu"


def build_model(cfg: TrainConfig, venv: VecEnv) -> BaseAlgorithm:
    """The SB3 model of the run on ``venv``."""
    hp = cfg.resolved()
    for key in RUN_KEYS:
        if key not in ("policy", "action_noise"):
            hp.pop(key, None)
    policy = hp.pop("policy", "MlpPolicy")
    noise = hp.pop("action_noise", None)
    if noise:
        dim = venv.action_space.shape[0]
        hp["action_noise"] = NormalActionNoise(np.zeros(dim), float(noise["normal"]) * np.ones(dim))
    if "policy_kwargs" in hp:
        hp["policy_kwargs"] = policy_kwargs(hp["policy_kwargs"])
    device = resolve_device(cfg.device)
    return algorithms()[cfg.algo](policy, venv, seed=cfg.seed, verbose=0, device=device, **hp)


ACTIVATIONS = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU, "elu": torch.nn.ELU, "leaky_relu": torch.nn.LeakyReLU}


def policy_kwargs(kw: dict[str, Any]) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` from a YAML mapping: ``activation_fn`` given by name (``ACTIVATIONS``, as
    rl-baselines3-zoo writes ``nn.ReLU``); a name it does not know is a ValueError listing them."""
    out = dict(kw)
    act = out.get("activation_fn")
    if isinstance(act, str):
        name = act.removeprefix("nn.").lower().replace("leakyrelu", "leaky_relu")
        if name not in ACTIVATIONS:
            raise ValueError(f"policy_kwargs activation_fn={act!r} is not one of {sorted(ACTIVATIONS)}")
        out["activation_fn"] = ACTIVATIONS[name]
    return out


class ValidationCallback(BaseCallback):
    """Evaluates the model on the first scenarios of the validation suite every ``eval_freq`` steps, appends
    (timesteps, wall seconds, mean return, success rate) to the learning curve, writes checkpoints atomically and
    refreshes the scenario pool. All of it at rollout boundaries, after the update (``_on_rollout_start`` comes
    after ``train()``), so a checkpoint holds the model of its step count and a curve point the model it names."""

    def __init__(
        self, cfg: TrainConfig, out_dir: Path, curve: list[dict[str, float]], pool: Any = None, wall0: float = 0.0
    ) -> None:
        super().__init__()
        self.cfg, self.out_dir, self.curve, self.pool = cfg, out_dir, curve, pool
        self._next_eval = cfg.eval_freq or math.inf
        self._next_ckpt = cfg.checkpoint_freq
        self.best: tuple[float, float] | None = None
        self._entries: list | None = None  # the validation scenarios, drawn once per run
        self._t0 = time.perf_counter() - wall0  # wall clock of the run (resumed runs continue theirs)
        self._rollouts = 0
        self._threads = int(cfg.resolved().get("torch_threads", 1))
        self._ambient_threads = torch.get_num_threads()

    def wall_s(self) -> float:
        return time.perf_counter() - self._t0

    def _on_training_start(self) -> None:
        self._ambient_threads = torch.get_num_threads()
        done = self.model.num_timesteps
        while self._next_eval <= done:
            self._next_eval += self.cfg.eval_freq
        while self._next_ckpt <= done:
            self._next_ckpt += self.cfg.checkpoint_freq

    # Threads: the rollout's small batches on one torch thread, the update's big ones on torch_threads; the
    # count the caller had is restored at the end, so a run's numbers do not depend on it.
    def _on_rollout_end(self) -> None:
        torch.set_num_threads(self._threads)

    def _on_training_end(self) -> None:
        torch.set_num_threads(self._ambient_threads)

    def _on_rollout_start(self) -> None:
        torch.set_num_threads(1)
        self._rollouts += 1
        if self._rollouts == 1:
            return  # the first rollout of learn(): nothing was updated since the last boundary
        steps = self.model.num_timesteps
        if steps >= self._next_eval:
            while self._next_eval <= steps:
                self._next_eval += self.cfg.eval_freq
            self.evaluate()
        if self.pool is not None:
            self.pool.refresh()
        if steps >= self._next_ckpt:
            while self._next_ckpt <= steps:
                self._next_ckpt += self.cfg.checkpoint_freq
            save_checkpoint(self.model, self.out_dir, self.curve, self.wall_s(), run_state=self._run_state())

    def _on_step(self) -> bool:
        return True

    def _run_state(self) -> dict[str, Any] | None:
        """What an exact resume needs beside the model (the native layout only)."""
        from agents.sb3_vec import NativeVecEnv

        venv = self.model.get_env()
        if not isinstance(venv, NativeVecEnv):
            return None
        from agents.run_state import capture

        return capture(self.model, venv, self.pool, self)

    def get_state(self) -> dict[str, Any]:
        return {"next_eval": self._next_eval, "next_ckpt": self._next_ckpt, "best": self.best}

    def set_state(self, state: dict[str, Any]) -> None:
        self._next_eval, self._next_ckpt, self.best = state["next_eval"], state["next_ckpt"], state["best"]

    def evaluate(self) -> None:

        if self._entries is None:
            self._entries = validation_entries(self.cfg)
        returns, success = evaluate_batch(self.model, [e.scenario for e in self._entries], self.cfg)
        row = {
            "timesteps": float(self.model.num_timesteps),
            "wall_s": round(self.wall_s(), 3),
            "mean_return": float(np.mean(returns)),
            "success_rate": float(np.mean(success)),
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


def validation_entries(cfg: TrainConfig) -> list[Any]:
    """The run's validation scenarios: ``eval_scenarios`` windows of the validation suite, pooled over the run's
    DEMs (an equal share of each, the first windows of each DEM's suite): selection never sees a test window."""
    from agents.suites import suite
    from uav_env.io.dem_paths import resolve_dem

    dem = cfg.env_kwargs.get("dem", "jacksboro")
    dems = [dem] if isinstance(dem, str | Path) else list(dem)
    if cfg.env_kwargs.get("scenario", "random") != "random" or dems == ["jacksboro"]:
        return suite("validation", n=cfg.eval_scenarios)
    share = -(-cfg.eval_scenarios // len(dems))
    pooled = [suite("validation", dem=resolve_dem(d), n=share) for d in dems]
    return [e for k in range(share) for entries in pooled for e in entries[k : k + 1]][: cfg.eval_scenarios]


def _eval_kwargs(cfg: TrainConfig) -> dict[str, Any]:
    return {k: v for k, v in cfg.env_kwargs.items() if k not in ("scenario", "dem", "generator")}


def evaluate_batch(model: Any, scenarios: list[Any], cfg: TrainConfig) -> tuple[np.ndarray, np.ndarray]:
    """(returns, success) of one deterministic episode per scenario, all stepped together in the native vector
    env (env i pinned to scenario i, the run's observation options, no shaping: the env's own reward)."""
    from gymnasium.vector import AutoresetMode

    import agents.shaping  # noqa: F401  (registers the planner fields of field_sensor)
    from uav_env.envs.env import EnvConfig
    from uav_env.envs.pool import WorldPool
    from uav_env.envs.vector import UAVTerrainDiscreteVectorEnv, UAVTerrainVectorEnv

    discrete = cfg.env_id == "UAVTerrainDiscrete-v0"
    kwargs = _eval_kwargs(cfg)
    max_steps = int(kwargs.pop("max_steps", 1000))
    cls = UAVTerrainDiscreteVectorEnv if discrete else UAVTerrainVectorEnv
    sensing = EnvConfig.from_kwargs({**kwargs, "max_steps": max_steps})  # the run's observation (its sensor too)
    pool = WorldPool([sensing.sensed_world(s, discrete) for s in scenarios], discrete)
    n = len(scenarios)
    venv = cls(
        num_envs=n,
        max_episode_steps=max_steps,
        pool=pool,
        pool_pinned=True,
        shape_rewards=False,
        autoreset_mode=AutoresetMode.NEXT_STEP,
        **kwargs,
    )
    obs, _ = venv.reset(seed=0)
    returns, success = np.zeros(n), np.zeros(n, dtype=bool)
    running = np.ones(n, dtype=bool)
    masked = type(model).__name__ == "MaskablePPO"
    while running.any():
        if masked:
            action, _ = model.predict(obs, deterministic=True, action_masks=venv.action_masks())
        else:
            action, _ = model.predict(obs, deterministic=True)
        obs, rew, term, trunc, info = venv.step(action)
        returns[running] += rew[running]
        success |= running & info["is_success"]
        running &= ~(term | trunc)
    venv.close()
    return returns, success


def write_curve(out_dir: Path, curve: list[dict[str, float]]) -> None:
    """``learning_curve.csv``, rewritten atomically."""
    with atomic_path(out_dir / "learning_curve.csv") as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CURVE_FIELDS, extrasaction="ignore")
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
    an exact resume, ``agents.run_state``) atomically, then ``state.json`` naming them; older checkpoints are
    removed."""
    ckpt_dir = out_dir / "checkpoints"
    path = ckpt_dir / f"step_{model.num_timesteps:09d}.zip"
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        model.save(f)
    buffer = None
    if getattr(model, "replay_buffer", None) is not None:
        buffer = path.with_suffix(".buffer.pkl")
        with atomic_path(buffer) as tmp:
            model.save_replay_buffer(tmp)
    run = None
    if run_state is not None:
        from agents.run_state import write

        run = path.with_suffix(".run.pkl")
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


def config_differences(saved: dict[str, Any], cfg: TrainConfig, ignore: tuple[str, ...] = ()) -> list[str]:
    """The fields of ``cfg`` whose value differs from the ``saved`` config record (``asdict`` of a TrainConfig)."""

    def plain(x: Any) -> Any:  # tuples and lists compare equal, as they do after the YAML round trip
        return json.loads(json.dumps(x, default=str))

    mine = asdict(cfg)
    defaults = asdict(TrainConfig(algo=cfg.algo, env_id=cfg.env_id, timesteps=cfg.timesteps))
    return [k for k in mine if k not in ignore and plain(saved.get(k, defaults[k])) != plain(mine[k])]


def _check_run_dir(cfg: TrainConfig, out: Path, resume: bool) -> None:
    """Refuse to overwrite a run of another config, and to resume a run with other settings, naming the fields."""
    path = out / "config.yaml"
    if resume and not path.is_file():
        raise ValueError(f"--resume: no run to resume in {out} (config.yaml is missing)")
    if not path.is_file():
        return
    try:
        saved = yaml.safe_load(path.read_text())["config"]
        if not isinstance(saved, dict):
            raise TypeError("no config mapping")
    except Exception as exc:
        raise ValueError(f"{path}: not a run's config.yaml ({type(exc).__name__}: {exc})") from None
    diff = config_differences(saved, cfg, ignore=("timesteps",) if resume else ())
    if diff:
        fields = ", ".join(f"{k}: {saved.get(k)!r} there, {getattr(cfg, k)!r} here" for k in diff)
        what = "resume it with the same settings" if resume else "use another --out, or --resume with its settings"
        raise ValueError(f"{out} holds a run of another config ({fields}); {what}")


def train(cfg: TrainConfig, out_dir: str | Path, resume: bool = False, progress_bar: bool = False) -> Path:
    """Run (or continue) a training run; returns the path of the final ``model.zip``. A run directory that holds
    a run of another config is refused (naming the differing fields), as is a resume with other settings."""
    out = Path(out_dir)
    _check_run_dir(cfg, out, resume)
    out.mkdir(parents=True, exist_ok=True)
    pool = build_pool(cfg, progress=progress_bar)
    try:
        return _train(cfg, out, resume, progress_bar, pool)
    finally:
        if pool is not None:
            pool.close()


def _train(cfg: TrainConfig, out: Path, resume: bool, progress_bar: bool, pool: Any) -> Path:
    venv = build_vec_env(cfg, pool)
    curve: list[dict[str, float]] = []
    state_file = out / "state.json"
    wall0 = 0.0
    device = resolve_device(cfg.device)
    if resume and state_file.is_file():
        state = json.loads(state_file.read_text())
        model = algorithms()[cfg.algo].load(out / "checkpoints" / state["checkpoint"], env=venv, device=device)
        if state.get("buffer"):
            model.load_replay_buffer(out / "checkpoints" / state["buffer"])
        wall0 = float(state.get("wall_s", 0.0))
        if (out / "learning_curve.csv").is_file():
            with open(out / "learning_curve.csv") as f:
                curve = [{k: float(v) for k, v in row.items() if v not in (None, "")} for row in csv.DictReader(f)]
    callback = ValidationCallback(cfg, out, curve, pool=pool, wall0=wall0)
    if resume and state_file.is_file() and state.get("run_state"):  # an exact resume: the run's state too
        from agents.run_state import read, restore

        restore(read(out / "checkpoints" / state["run_state"]), model, venv, pool, callback)
    if not (resume and state_file.is_file()):
        model = build_model(cfg, venv)
        write_config(cfg, out)
        if cfg.bc is not None:
            from agents.bc import pretrain_from_planner

            gamma = float(cfg.resolved().get("gamma", 0.99))
            log = pretrain_from_planner(
                model,
                env_factory(cfg, 0),
                cfg.bc,
                cfg.bc_episodes,
                cfg.dagger_rounds,
                seed=cfg.seed + 10_000,
                gamma=gamma,
            )
            with atomic_path(out / "bc.json") as tmp:
                tmp.write_text(json.dumps([asdict(r) for r in log], indent=1))
        if cfg.eval_freq:  # the curve starts before any RL step (what cloning alone achieves)
            callback.init_callback(model)
            callback.evaluate()
    remaining = cfg.timesteps - model.num_timesteps
    if remaining > 0:
        callbacks: list[BaseCallback] = [callback] + ([TqdmCallback(cfg.timesteps)] if progress_bar else [])
        model.learn(remaining, callback=callbacks, reset_num_timesteps=False)
    callback.init_callback(model)
    if not curve or curve[-1]["timesteps"] < model.num_timesteps:
        callback.evaluate()
    save_checkpoint(model, out, curve, callback.wall_s())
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
            "stable_baselines3": stable_baselines3.__version__,
            "gymnasium": gymnasium.__version__,
            "torch": str(torch.__version__),
            "numpy": np.__version__,
            "uav_env": uav_env.__version__,
        },
    }
    with atomic_path(out / "config.yaml") as tmp:
        tmp.write_text(yaml.safe_dump(record, sort_keys=False))
