"""A training run's config: ``TrainConfig`` (validated on construction, unknown or ill-typed hyperparameters are
errors naming them), the YAML hyperparameters of ``agents/configs/<algo>.yaml`` per env id (rl-baselines3-zoo
style) and the comparison of a config with the one saved in a run directory."""

from __future__ import annotations

import inspect
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from agents.algorithms import algorithms
from planners.base import planner_spec
from uav_env.envs.env import MAX_SHIELD_LEGS

CONFIG_DIR = Path(__file__).resolve().parents[1] / "configs"
ENV_IDS = ("UAVTerrain-v0", "UAVTerrainDiscrete-v0")
SHAPINGS = ("isaa-field", "bestcost-field", "isaa-path", "eaco-path", "fluid-path")
VEC_LAYOUTS = ("native", "dummy")
DEVICES = ("cpu", "cuda", "auto")
BC_EXPERTS = ("plan", "cost-to-go")
# YAML keys that configure the run, not the algorithm's constructor
RUN_KEYS = (
    "n_envs",
    "policy",
    "action_noise",
    "pool_size",
    "pool_refresh",
    "torch_threads",
    "learning_rate_final",
    "shield_share",
    "shield_anchor",
    "shield_penalty",
    "shield_penalty_legs",
)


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
        bc_expert: who labels the states: ``"plan"`` (the planner's plan, replanned 200 m off it; the continuous
            env's default) or ``"cost-to-go"`` (the exact field's choice from every state: the discrete env's
            default for a planner with ``PlannerSpec.exact_expert``, and in the continuous env
            ``agents.training.ctg_expert_continuous``); None: the env's default.
        bc_epochs: passes over the aggregated demonstrations at each cloning (after the demonstrations and after
            each DAgger round).
        bc_scenarios: > 0: the cloning's episodes cycle over that many scenarios drawn once (each expert field is
            computed once, so more episodes cost less); 0: a new draw each episode.
        eval_freq: timesteps between validation-suite evaluations (0: only at the end).
        eval_scenarios: scenarios of the validation suite used.
        checkpoint_freq: timesteps between checkpoints.
        hyperparams: YAML overrides merged over ``agents/configs/<algo>.yaml`` (with the run keys ``n_envs``,
            ``pool_size``, ``pool_refresh`` (scenarios replaced between rollouts), ``torch_threads``,
            ``learning_rate_final`` (the rate decays linearly from ``learning_rate`` to it over the run),
            ``shield_share`` (with ``env_kwargs`` ``shield_legs``: the share of the envs that fly with the shield,
            the others without; :mod:`agents.training.mixed_vec`), ``shield_anchor`` (with ``shield_share``,
            ``init_from`` and the env option ``shield_sensor``: after each rollout, the policy's actions on the
            shielded envs' observations are pulled toward those of the policy it started from, with this weight;
            :mod:`agents.training.anchor`)).
        vec: ``"native"`` (the compiled vector env and a scenario pool) or ``"dummy"`` (DummyVecEnv, the old layout).
        device: torch device: ``"cpu"`` (the default for MLP policies), ``"cuda"`` or ``"auto"`` (CUDA if present).
        init_from: fine-tune: start from this model's policy weights (a shipped agent's name or a model directory
            holding ``model.zip`` and ``config.yaml``; :mod:`agents.training.init_from`) instead of a fresh policy;
            None: a fresh one.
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
    bc_expert: str | None = None
    bc_epochs: int = 10
    bc_scenarios: int = 0
    eval_freq: int = 10_000
    eval_scenarios: int = 5
    checkpoint_freq: int = 10_000
    hyperparams: dict[str, Any] = field(default_factory=dict)
    vec: str = "native"
    device: str = "cpu"
    init_from: str | None = None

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
        for name in ("timesteps", "eval_scenarios", "checkpoint_freq", "bc_episodes", "bc_epochs"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"{name}={v!r} must be an integer >= 1")
        if not (isinstance(self.bc_scenarios, int) and self.bc_scenarios >= 0):
            raise ValueError(f"bc_scenarios={self.bc_scenarios!r} must be an integer >= 0 (0: a new draw each episode)")
        if not (isinstance(self.dagger_rounds, int) and self.dagger_rounds >= 0):
            raise ValueError(f"dagger_rounds={self.dagger_rounds!r} must be an integer >= 0")
        if self.dagger_rounds and self.bc is None:
            raise ValueError(f"dagger_rounds={self.dagger_rounds} needs bc (the expert planner)")
        check_bc_expert(self.bc, self.bc_expert)
        check_init_from(self.init_from, self.bc)
        if not (isinstance(self.eval_freq, int) and self.eval_freq >= 0):
            raise ValueError(f"eval_freq={self.eval_freq!r} must be an integer >= 0")
        if self.algo in algorithms():
            check_hyperparams(self.algo, self.hyperparams)
            check_learning_rate_final(self.resolved())
            check_shield_share(self.resolved(), self.env_kwargs, self.vec, self.env_id)
            check_shield_anchor(self.resolved(), self.env_kwargs, self.init_from)
            check_shield_penalty(self.resolved())
            extractor = (self.resolved().get("policy_kwargs") or {}).get("features_extractor_class")
            if extractor == "shield_mode" and not self.env_kwargs.get("shield_sensor"):
                raise ValueError(
                    "hyperparameter policy_kwargs features_extractor_class='shield_mode' splits the first layer by "
                    "the shield sensor, the observation's last slot: it needs --env-kwarg shield_sensor=True"
                )
        check_env_kwargs(self.env_id, self.env_kwargs)
        random = self.env_kwargs.get("scenario", "random") == "random"
        if self.vec == "native" and random and self.env_kwargs.get("wind") is not None:
            raise ValueError(
                f"env_kwargs wind={self.env_kwargs['wind']!r}: the native layout's scenario pool draws its wind from "
                "the generator (generator={'wind': {'speed_mps': (low, high)}}, uav-train --wind LOW-HIGH); the env "
                "option wind= adds a fixed wind to fixed scenarios (or use vec='dummy')"
            )

    def resolved(self) -> dict[str, Any]:
        """The YAML hyperparameters with this run's overrides applied."""
        return {**load_hyperparams(self.algo, self.env_id), **self.hyperparams}


def check_init_from(init_from: str | None, bc: str | None) -> None:
    """Raise ValueError unless ``init_from`` is None or a non-empty name or path, without ``bc`` (cloning would
    overwrite the weights it starts from)."""
    if init_from is None:
        return
    if not (isinstance(init_from, str) and init_from.strip()):
        raise ValueError(f"init_from={init_from!r} must be a shipped agent's name or a model directory")
    if bc is not None:
        raise ValueError(
            f"init_from={init_from!r} with bc={bc!r}: cloning would overwrite the weights it starts from; use one "
            "of the two"
        )


def check_bc_expert(bc: str | None, expert: str | None) -> None:
    """Raise ValueError unless ``expert`` is None or one of :data:`BC_EXPERTS` with a ``bc`` planner that has it."""
    if expert is None:
        return
    if expert not in BC_EXPERTS:
        raise ValueError(f"bc_expert={expert!r} is not one of {[None, *BC_EXPERTS]}")
    if bc is None:
        raise ValueError(f"bc_expert={expert!r} needs bc (the expert planner)")
    if expert == "cost-to-go" and not planner_spec(bc).exact_expert:
        raise ValueError(f"bc_expert='cost-to-go' needs a planner with an exact cost-to-go field (isaa); got bc={bc!r}")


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
    for key in ("n_envs", "pool_size", "torch_threads", *POSITIVE_INTS):
        if key not in valid:
            continue
        v = hyper.get(key, 1)
        if not (isinstance(v, int) and not isinstance(v, bool) and v >= 1):
            raise ValueError(f"hyperparameter {key}={v!r} must be an integer >= 1")
    check_policy_hyperparams(algo, hyper)
    v = hyper.get("pool_refresh", 0)
    if not (isinstance(v, int) and not isinstance(v, bool) and v >= 0):
        raise ValueError(f"hyperparameter pool_refresh={v!r} must be an integer >= 0")


def check_learning_rate_final(hyper: dict[str, Any]) -> None:
    """Raise ValueError unless the run key ``learning_rate_final`` of the resolved hyperparameters is absent or a
    number in [0, ``learning_rate``] (a constant rate to decay from)."""
    final, lr = hyper.get("learning_rate_final"), hyper.get("learning_rate")
    if final is None:
        return
    number = isinstance(final, int | float) and not isinstance(final, bool)
    if not (number and isinstance(lr, int | float) and not isinstance(lr, bool) and 0.0 <= final <= lr):
        raise ValueError(
            f"hyperparameter learning_rate_final={final!r} (the linear decay's last rate) must be a number in "
            f"[0, learning_rate={lr!r}]"
        )


def shielded_envs(n_envs: int, share: float) -> int:
    """How many of ``n_envs`` envs fly with the shield at ``shield_share`` ``share``: ``round(n_envs * share)``."""
    return round(n_envs * share)


def check_shield_share(hyper: dict[str, Any], env_kwargs: dict[str, Any], vec: str, env_id: str) -> None:
    """Raise ValueError unless the run key ``shield_share`` is absent, or a number in (0, 1) that leaves at least
    one env with the shield and one without, in the native layout of the continuous env with ``shield_legs`` set."""
    share = hyper.get("shield_share")
    if share is None:
        return
    if not (isinstance(share, int | float) and not isinstance(share, bool) and 0.0 < share < 1.0):
        raise ValueError(f"hyperparameter shield_share={share!r} (the share of envs with the shield) must be in (0, 1)")
    legs = env_kwargs.get("shield_legs", 0)
    if env_id != "UAVTerrain-v0" or vec != "native" or not legs:
        raise ValueError(
            f"hyperparameter shield_share={share!r} needs the continuous env (UAVTerrain-v0, got {env_id!r}) in the "
            f"native layout (got vec={vec!r}) with the env option shield_legs >= 1 (got {legs!r}): "
            "--env-kwarg shield_legs=3"
        )
    n = hyper.get("n_envs", 1)
    k = shielded_envs(n, share)
    if not 1 <= k < n:
        raise ValueError(
            f"hyperparameter shield_share={share!r} of n_envs={n} gives {k} shielded envs; it must leave at least "
            "one env with the shield and one without"
        )


def _positive_number(v: object) -> bool:
    """Whether ``v`` is a finite number > 0 (not a bool: True is not a weight)."""
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and v > 0


def check_shield_anchor(hyper: dict[str, Any], env_kwargs: dict[str, Any], init_from: str | None) -> None:
    """Raise ValueError unless the run key ``shield_anchor`` is absent, or a positive number in a run with
    ``shield_share`` (some envs shielded), ``init_from`` (the policy the shielded envs' actions are anchored to)
    and the env option ``shield_sensor`` (how the anchor tells a shielded env's observation)."""
    w = hyper.get("shield_anchor")
    if w is None:
        return
    if not _positive_number(w):
        raise ValueError(f"hyperparameter shield_anchor={w!r} (the anchor's weight) must be a finite number > 0")
    missing = [
        what
        for what, ok in (
            ("--hyper shield_share=F", hyper.get("shield_share") is not None),
            ("--init-from SOURCE", init_from is not None),
            ("--env-kwarg shield_sensor=True", bool(env_kwargs.get("shield_sensor"))),
        )
        if not ok
    ]
    if missing:
        raise ValueError(
            f"hyperparameter shield_anchor={w!r} anchors the shielded envs' actions to the policy the run started "
            f"from; it needs {', '.join(missing)}"
        )


def check_shield_penalty(hyper: dict[str, Any]) -> None:
    """Raise ValueError unless the run key ``shield_penalty`` is absent, or a finite number > 0 in a run with
    ``shield_share`` (the plain envs it penalises, and the shielded half's ``shield_legs`` as the default
    look-ahead), with ``shield_penalty_legs`` absent or an integer in [1, MAX_SHIELD_LEGS]."""
    p = hyper.get("shield_penalty")
    if p is None:
        if hyper.get("shield_penalty_legs") is not None:
            raise ValueError(
                f"hyperparameter shield_penalty_legs={hyper['shield_penalty_legs']!r} is the shield penalty's "
                "look-ahead; it needs --hyper shield_penalty=P"
            )
        return
    if not _positive_number(p):
        raise ValueError(
            f"hyperparameter shield_penalty={p!r} (the reward a plain leg the shield's test flags loses) must be "
            "a finite number > 0"
        )
    if hyper.get("shield_share") is None:
        raise ValueError(
            f"hyperparameter shield_penalty={p!r} penalises the plain envs of a shield mix; it needs "
            "--hyper shield_share=F (and --env-kwarg shield_legs=K, the shield's look-ahead)"
        )
    legs = hyper.get("shield_penalty_legs")
    if legs is not None and not (isinstance(legs, int) and not isinstance(legs, bool) and 1 <= legs <= MAX_SHIELD_LEGS):
        raise ValueError(
            f"hyperparameter shield_penalty_legs={legs!r} (the penalty's escape look-ahead) must be an integer in "
            f"[1, {MAX_SHIELD_LEGS}]"
        )


POSITIVE_INTS = ("n_steps", "batch_size", "n_epochs", "buffer_size", "target_update_interval")


def check_policy_hyperparams(algo: str, hyper: dict[str, Any]) -> None:
    """The values SB3 would fail on deep inside (or train nonsense with): ``gamma`` in (0, 1], a positive
    ``learning_rate``, ``policy`` an MLP (the env's observation is a flat vector), ``policy_kwargs`` a mapping
    whose ``net_arch`` is a list of layer widths or a mapping of them."""
    gamma = hyper.get("gamma", 0.99)
    if isinstance(gamma, int | float) and not isinstance(gamma, bool) and not 0.0 < gamma <= 1.0:
        raise ValueError(f"hyperparameter gamma={gamma!r} (the agent's discount) must lie in (0, 1]")
    lr = hyper.get("learning_rate", 1e-3)
    if isinstance(lr, int | float) and not isinstance(lr, bool) and not lr > 0:
        raise ValueError(f"hyperparameter learning_rate={lr!r} must be > 0")
    policy = hyper.get("policy", "MlpPolicy")
    if policy != "MlpPolicy":
        raise ValueError(
            f"hyperparameter policy={policy!r} is not allowed: the envs' observation is a flat vector, so the "
            "policy is 'MlpPolicy' (set its layers with policy_kwargs={'net_arch': [64, 64]})"
        )
    pk = hyper.get("policy_kwargs", {})
    if not isinstance(pk, dict):
        raise ValueError(f"hyperparameter policy_kwargs={pk!r} must be a mapping (e.g. {{'net_arch': [64, 64]}})")

    def widths(x: Any) -> bool:
        return isinstance(x, list | tuple) and all(isinstance(w, int) and not isinstance(w, bool) and w >= 1 for w in x)

    from agents.algorithms import policy_kwargs

    policy_kwargs(pk)  # the names it maps (activation_fn, features_extractor_class): an unknown one raises
    arch = pk.get("net_arch", [])
    if not (widths(arch) or (isinstance(arch, dict) and arch and all(widths(v) for v in arch.values()))):
        raise ValueError(
            f"hyperparameter policy_kwargs net_arch={arch!r} must be a list of layer widths (e.g. [64, 64]) or a "
            "mapping of them (e.g. {'pi': [64], 'vf': [64]})"
        )


def check_env_kwargs(env_id: str, env_kwargs: Any) -> None:
    """The run's ``env_kwargs`` are the env's options (:class:`uav_env.envs.env.EnvConfig`): checked now, before
    anything is written, as ``gym.make(env_id, **env_kwargs)`` would check them (unknown options, ill-typed
    values, options of the other env)."""
    if not isinstance(env_kwargs, dict) or not all(isinstance(k, str) for k in env_kwargs):
        raise ValueError(f"env_kwargs={env_kwargs!r} must be a mapping of env option names to values")
    import agents.shaping  # noqa: F401  (registers the planner fields of field_sensor)
    from uav_env.envs.env import EnvConfig

    EnvConfig.from_kwargs(env_kwargs).check_env_kind(env_id == "UAVTerrainDiscrete-v0")


def config_differences(saved: dict[str, Any], cfg: TrainConfig, ignore: tuple[str, ...] = ()) -> list[str]:
    """The fields of ``cfg`` whose value differs from the ``saved`` config record (``asdict`` of a TrainConfig)."""

    def plain(x: Any) -> Any:  # tuples and lists compare equal, as they do after the YAML round trip
        return json.loads(json.dumps(x, default=str))

    mine = asdict(cfg)
    defaults = asdict(TrainConfig(algo=cfg.algo, env_id=cfg.env_id, timesteps=cfg.timesteps))
    return [k for k in mine if k not in ignore and plain(saved.get(k, defaults[k])) != plain(mine[k])]
