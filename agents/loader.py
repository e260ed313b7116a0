"""Load a shipped (or any trained) agent so that it flies as it was trained: ``load_agent("ppo-continuous")``.

An agent is a model directory (``model.zip`` + ``config.yaml``, as ``uav-train --export`` writes it). The env
options it was trained with come from its config (:data:`RESTORED_KEYS`), so ``agent.make_env()`` gives the env
it was trained in; flying a model in a plain ``gym.make("UAVTerrain-v0")`` instead feeds it observations on
another scale. The options of where it flew (``scenario``, ``dem``, ``generator``) and of drawing (``render_*``)
are not restored: they are the caller's to choose.

Trust: SB3 model files are pickles, and a crafted one can run code when SB3 unpickles it. Load model files only
from trusted sources. This loader never unpickles the pickled entries of a model's ``data``: it rebuilds each one
it needs from the run's ``config.yaml`` and the env (the spaces, the policy class among SB3's own aliases, the
schedules as constants: the config's or their readable value; a schedule that is not constant, a ``lambda``, by
the config's number or the algorithm's default, with a warning, as inference does not use it), leaves the
run-time ones (last observation, episode buffers) empty, and refuses a file that holds any other pickled entry;
the weights are read by ``torch.load(weights_only=True)``.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import re
import warnings
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

import uav_env  # noqa: F401  (registers the env ids)
from agents.algorithms import action_noise, algorithms, learning_rate, policy_kwargs
from uav_env.envs.observation import EgocentricObservation

MODELS_DIR = Path(__file__).resolve().parent / "models"
# the env options that change what a policy sees (the observation's) or may choose (the discrete action masks)
OBSERVATION_KEYS = (*(f.name for f in dataclasses.fields(EgocentricObservation)), "dead_end_masks")
# the env options of where an agent flies and of drawing: the caller's, never restored from the training run
NOT_RESTORED = ("scenario", "dem", "generator", "render_size", "render_3d")
# ... but the weather of the training pool's generator is how it was trained: restored (the caller's generator wins)
GENERATOR_RESTORED = ("wind", "objective")
# the env options that make the air move (with the generator's wind and a scenario's wind fields)
WEATHER_KEYS = ("wind", "turbulence", "gusts")
TRUST_NOTE = (
    "SB3 model files (model.zip) are pickles: load them only from trusted sources (this loader rebuilds the "
    "pickled entries from config.yaml instead of unpickling them, and refuses a file with others)"
)
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]*")


def observation_kwargs(config: dict[str, Any]) -> dict[str, Any]:
    """The options of a run config's ``env_kwargs`` that its policy sees the world through: the observation's
    (the fields of ``EgocentricObservation``) and ``dead_end_masks``."""
    return {k: v for k, v in env_kwargs_of(config).items() if k in OBSERVATION_KEYS}


def restored_kwargs(config: dict[str, Any]) -> dict[str, Any]:
    """Every option of a run config's ``env_kwargs`` that ``load_agent(...).make_env()`` restores: all of them but
    :data:`NOT_RESTORED` (the observation's, ``dead_end_masks``, ``shield_legs``, ``max_steps``, the reward's, the
    weather: ``wind``, ``turbulence``, ``gusts``), and of the ``generator`` overrides the weather it drew
    (:data:`GENERATOR_RESTORED`: its ``wind`` draw and ``objective``)."""
    kw = env_kwargs_of(config)
    out = {k: v for k, v in kw.items() if k not in NOT_RESTORED}
    gen = kw.get("generator")
    weather = {k: v for k, v in gen.items() if k in GENERATOR_RESTORED} if isinstance(gen, dict) else {}
    if weather:
        out["generator"] = weather
    return out


def weather_of(kwargs: dict[str, Any]) -> str:
    """What moves the air in an env of options ``kwargs``, in words ("" for still, calm air): the ``wind`` option,
    the generator's wind draw, the wind fields of a given Scenario, the turbulence and the gusts."""
    parts = []
    gen = kwargs.get("generator") or {}
    wind = gen.get("wind") if isinstance(gen, dict) else None
    if kwargs.get("wind") is not None:
        parts.append(f"wind={_plain(kwargs['wind'])!r}")
    if wind is not None:
        parts.append(f"a drawn wind {_plain(wind)!r}")
    scenario = kwargs.get("scenario")
    if scenario is not None and not isinstance(scenario, str) and getattr(scenario, "wind_fields", ()):
        parts.append(f"the wind of scenario {scenario.name!r}")
    for key in ("turbulence", "gusts"):
        if kwargs.get(key) is not None:
            parts.append(f"{key}={_plain(kwargs[key])!r}")
    return ", ".join(parts)


def observation_default(key: str) -> Any:
    """The env's default of an observation option (or ``dead_end_masks``): what a model trained without it saw."""
    from uav_env.envs.env import EnvConfig

    f = EnvConfig.__dataclass_fields__[key]
    return f.default if f.default is not dataclasses.MISSING else f.default_factory()  # type: ignore[misc]


def env_kwargs_of(config: dict[str, Any]) -> dict[str, Any]:
    """A run config's ``env_kwargs`` (a mapping); ValueError naming the value otherwise."""
    kw = config.get("env_kwargs")
    if kw is None:
        return {}
    if not isinstance(kw, dict) or not all(isinstance(k, str) for k in kw):
        raise ValueError(f"config env_kwargs={kw!r} must be a mapping of env option names to values")
    return dict(kw)


@dataclass(frozen=True, eq=False)
class Agent:
    """A trained agent: its SB3 ``model``, the ``env_id`` it flies, the env options ``env_kwargs`` it was trained
    with (all of them but :data:`NOT_RESTORED`), its run ``config`` and ``path``."""

    name: str
    path: Path
    model: Any
    env_id: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    config: dict[str, Any] = field(default_factory=dict)

    def make_env(self, **kwargs: Any) -> gym.Env:
        """``gym.make(env_id, **training options, **kwargs)``: ``kwargs`` may set where it flies (``scenario``,
        ``dem``, ...) and override ``max_steps``, ``shield_legs``, the reward's terms and the weather (the training
        pool's generator weather is merged under ``kwargs``' ``generator``); an observation option (or
        ``dead_end_masks``) in ``kwargs`` that differs from the training one is an error naming it (the policy
        would see another scale, or slots it was never trained with, e.g. ``wind_sensor=True`` for a model without
        it). An env whose weather is not the training's (wind, turbulence, gusts) flies, with a warning saying what
        the agent was trained on."""
        mine = self.env_kwargs
        trained = {k: mine[k] if k in mine else observation_default(k) for k in OBSERVATION_KEYS}
        clash = {k: v for k, v in kwargs.items() if k in OBSERVATION_KEYS and not _same(v, trained[k])}
        if clash:
            never = sorted(k for k in clash if k not in mine)
            hint = (
                f": it was never trained with the observation option(s) {never} (its policy reads a fixed "
                "observation); leave them out"
                if never
                else ""
            )
            raise ValueError(
                f"agent {self.name!r} was trained with { ({k: trained[k] for k in clash}) }; make_env got {clash}{hint}"
            )
        merged = {**mine, **kwargs}
        if "generator" in kwargs and isinstance(mine.get("generator"), dict):
            merged["generator"] = {**mine["generator"], **dict(kwargs["generator"] or {})}
        flies, was = weather_of(merged), weather_of(mine)
        if flies != was:
            warnings.warn(
                f"agent {self.name!r} was trained {('in ' + was) if was else 'in still, calm air'}; it flies here "
                f"{('in ' + flies) if flies else 'in still, calm air'}",
                stacklevel=2,
            )
        return gym.make(self.env_id, **merged)

    def predict(self, observation: np.ndarray, env: gym.Env | None = None, deterministic: bool = True) -> Any:
        """The model's action (MaskablePPO gets ``env``'s action masks)."""
        if type(self.model).__name__ == "MaskablePPO":
            if env is None:
                raise ValueError(f"agent {self.name!r} is a MaskablePPO: predict needs the env for its action masks")
            return self.model.predict(
                observation, deterministic=deterministic, action_masks=env.unwrapped.action_masks()
            )[0]
        return self.model.predict(observation, deterministic=deterministic)[0]


def _plain(x: Any) -> Any:
    """``x`` as plain JSON values (a YAML config's lists and a call's tuples alike)."""
    return json.loads(json.dumps(x, default=str))


def _same(a: Any, b: Any) -> bool:
    """Equal as plain values (a YAML config's lists equal the tuples of a call)."""
    return bool(_plain(a) == _plain(b))


def shipped_names() -> list[str]:
    return sorted(p.name for p in MODELS_DIR.iterdir() if (p / "model.zip").is_file()) if MODELS_DIR.is_dir() else []


def agent_dir(name_or_dir: str | Path) -> Path:
    """A shipped agent's directory (``agents/models/<name>``) or the given directory. A name is a name (letters,
    digits, ``_.+-``, never a path: ``"../x"`` is refused), a path is a path (a ``Path``, or a string with a
    separator or naming an existing directory); ``None`` and ``""`` are refused."""
    if isinstance(name_or_dir, Path):
        if not name_or_dir.is_dir():
            raise ValueError(f"agent {str(name_or_dir)!r}: no such model directory")
        return name_or_dir
    if not isinstance(name_or_dir, str) or not name_or_dir.strip():
        raise ValueError(
            f"agent {name_or_dir!r} must be a shipped agent's name {shipped_names()} or a model directory (a Path)"
        )
    if "/" in name_or_dir or "\\" in name_or_dir or name_or_dir.startswith("."):  # a path
        path = Path(name_or_dir)
        if not path.is_dir():
            raise ValueError(f"agent {name_or_dir!r}: no such model directory")
        return path
    if _NAME.fullmatch(name_or_dir) is None:
        raise ValueError(f"agent {name_or_dir!r} is not a valid agent name; shipped agents: {shipped_names()}")
    shipped = MODELS_DIR / name_or_dir
    if shipped.is_dir():
        return shipped
    if Path(name_or_dir).is_dir():  # a directory in the working directory, named without "./"
        return Path(name_or_dir)
    raise ValueError(
        f"agent {name_or_dir!r}: no such directory, nor a shipped agent; shipped agents: {shipped_names()}"
    )


def read_model_config(model_dir: Path) -> dict[str, Any]:
    """The run config of the model in ``model_dir`` (``config.yaml``, beside ``model.zip``); a missing file or a
    corrupt config raises ValueError naming it."""
    cfg_file, zip_file = model_dir / "config.yaml", model_dir / "model.zip"
    for f in (cfg_file, zip_file):
        if not f.is_file():
            raise ValueError(f"missing model file {f}")
    try:
        record = yaml.safe_load(cfg_file.read_text())
        cfg = record["config"]
    except (yaml.YAMLError, KeyError, TypeError, UnicodeDecodeError) as exc:
        raise ValueError(f"corrupt model config {cfg_file}: {type(exc).__name__}: {exc}") from None
    missing = [k for k in ("algo", "env_id") if not isinstance(cfg, dict) or not isinstance(cfg.get(k), str)]
    if missing:
        raise ValueError(f"corrupt model config {cfg_file}: config needs the key(s) {missing}")
    if cfg["algo"] not in algorithms():
        raise ValueError(f"corrupt model config {cfg_file}: algo={cfg['algo']!r} is not one of {sorted(algorithms())}")
    try:
        env_kwargs_of(cfg)
    except ValueError as exc:
        raise ValueError(f"corrupt model config {cfg_file}: {exc}") from None
    hyper = record.get("resolved_hyperparams") if isinstance(record, dict) else None
    if not isinstance(hyper, dict):  # an older config: the YAML defaults with the run's overrides
        from agents.training.config import load_hyperparams

        hyper = {**load_hyperparams(cfg["algo"], cfg["env_id"]), **(cfg.get("hyperparams") or {})}
    cfg = {**cfg, "resolved_hyperparams": hyper}
    return cfg


# ------------------------------------------------------------------------------------- reading model.zip safely
# pickled entries of SB3's ``data`` that hold run-time state (left empty: SB3 starts them afresh, and an exact
# resume puts them back from its run state) or that SB3 rebuilds from plain entries in ``_setup_model``
_EMPTY_ENTRIES = (
    "_last_obs",
    "_last_episode_starts",
    "_last_original_obs",
    "ep_info_buffer",
    "ep_success_buffer",
    "lr_schedule",
    "exploration_schedule",
    "rollout_buffer_class",
    "replay_buffer_class",
)
_SCHEDULE_ENTRIES = ("clip_range", "clip_range_vf", "learning_rate")
_CONSTANT = re.compile(r"ConstantSchedule\(val=([-+0-9.eE]+|inf|nan)\)")


def _space_facts(space: gym.Space) -> dict[str, str]:
    """What SB3 writes readably of a space in ``data`` (its type name, shape, dtype, and ``n`` of a Discrete)."""
    facts = {"type": type(space).__name__, "_shape": str(list(space.shape or ())), "dtype": str(space.dtype)}
    if hasattr(space, "n"):
        facts["n"] = str(space.n)
    return facts


def _check_space(zip_file: Path, what: str, saved: Any, space: gym.Space) -> None:
    if not isinstance(saved, dict):
        return
    mine = _space_facts(space)
    theirs = {k: str(saved[k]) for k in ("_shape", "dtype", "n") if k in saved}
    kind = str(saved.get(":type:", ""))
    diff = {k: (v, mine.get(k)) for k, v in theirs.items() if mine.get(k) != v}
    if mine["type"] not in kind or diff:
        shape = saved.get("_shape", "?")
        raise ValueError(
            f"{zip_file}: the model was trained on an {what} {kind.split('.')[-1].rstrip(chr(39) + '>')} of shape "
            f"{shape}{' n=' + str(saved['n']) if 'n' in saved else ''}; the env of its config.yaml gives "
            f"{space}: its config.yaml (env_id, env_kwargs such as patch_size) does not belong to this model.zip"
        )


def _schedule_value(
    algo: str, zip_file: Path, key: str, entry: dict[str, Any], hyper: dict[str, Any], config_wins: bool
) -> float | None:
    """The constant that replaces the pickled schedule ``key`` (``learning_rate``, ``clip_range``, ...): the
    config's number (``resolved_hyperparams`` of ``config.yaml``), else the schedule's own readable constant
    (``ConstantSchedule(val=...)``). A schedule that is not a constant (a ``lambda`` of the progress) is replaced
    by the config's number or, without one, by the algorithm's default, with a warning: for inference the schedules
    do not matter; training on from the model (``config_wins``, a resume) needs the config's number. A run with
    ``learning_rate_final`` gets its linear decay back (:func:`agents.algorithms.learning_rate`)."""
    if key == "learning_rate" and hyper.get("learning_rate_final") is not None:
        return learning_rate(hyper)  # the run's linear decay, rebuilt from its config
    value = hyper.get(key)
    number = float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None
    m = _CONSTANT.search(str(entry.get("value_schedule", "")))
    if m is not None:
        return number if number is not None else float(m.group(1))
    if number is None and config_wins:
        raise ValueError(
            f"{zip_file}: its {key} is a pickled schedule that is not a constant ({entry.get('value_schedule')!r}); "
            "this loader does not unpickle it: set the value in config.yaml's hyperparameters"
        )
    source = "config.yaml's hyperparameters"
    if number is None:
        default = inspect.signature(algorithms()[algo]).parameters.get(key)
        number = default.default if default is not None and isinstance(default.default, int | float) else None
        source = f"{algo}'s default"
    warnings.warn(
        f"{zip_file}: its {key} is a schedule that is not a constant "
        f"({entry.get('value_schedule') or entry.get(':type:', '?')}, not unpickled); "
        f"it is replaced by the constant {number} ({source}): the model predicts as trained, but training it "
        "further would use that constant",
        UserWarning,
        stacklevel=4,
    )
    return number


def safe_custom_objects(
    algo: str,
    zip_file: Path,
    observation_space: gym.Space,
    action_space: gym.Space,
    hyper: dict[str, Any],
    config_wins: bool = False,
) -> dict[str, Any]:
    """SB3 ``custom_objects`` for ``algo``'s ``load`` of ``zip_file`` that replace every pickled entry of its
    ``data`` (so that SB3 unpickles none): the spaces (checked against the readable facts SB3 wrote beside
    them: a model of other spaces is a ValueError naming both), the policy class (the config's ``policy`` among
    the algorithm's aliases, checked against the module SB3 wrote), ``policy_kwargs`` and ``action_noise`` from
    the config, the schedules from the config's number or their readable constant (a schedule that is not a
    constant, with a warning, by the algorithm's default where the config has none: :func:`_schedule_value`); a
    pickled entry of any other kind is refused.
    ``config_wins``: the config's hyperparameters replace the checkpoint's plain ones too (a resumed run trains
    with what its config says)."""
    try:
        with zipfile.ZipFile(zip_file) as z:
            data = json.loads(z.read("data"))
    except (zipfile.BadZipFile, KeyError, OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"corrupt model file {zip_file}: {type(exc).__name__}: {exc}") from None
    if not isinstance(data, dict):
        raise ValueError(f"corrupt model file {zip_file}: its data entry is not a JSON object")
    cls = algorithms()[algo]
    policy_name = hyper.get("policy", "MlpPolicy")
    if policy_name not in cls.policy_aliases:
        raise ValueError(
            f"hyperparameter policy={policy_name!r} is not one of {algo}'s policies {sorted(cls.policy_aliases)}"
        )
    policy_cls = cls.policy_aliases[policy_name]
    out: dict[str, Any] = {}
    for key, entry in data.items():
        pickled = isinstance(entry, dict) and ":serialized:" in entry
        if config_wins and not pickled and key in hyper and key not in ("policy", "policy_kwargs"):
            out[key] = hyper[key]
        if not pickled:
            continue
        if key == "observation_space":
            _check_space(zip_file, "observation space", entry, observation_space)
            out[key] = observation_space
        elif key == "action_space":
            _check_space(zip_file, "action space", entry, action_space)
            out[key] = action_space
        elif key == "policy_class":
            module = entry.get("__module__")
            if module is not None and module != policy_cls.__module__:
                raise ValueError(
                    f"{zip_file}: its policy comes from {module}, but config.yaml's algo={algo!r} uses "
                    f"{policy_cls.__module__}.{policy_cls.__name__}: this model.zip was trained with another "
                    "algorithm than its config.yaml says"
                )
            out[key] = policy_cls
        elif key == "policy_kwargs":
            out[key] = policy_kwargs(dict(hyper.get("policy_kwargs") or {}))
        elif key == "action_noise":
            out[key] = action_noise(hyper.get("action_noise"), action_space)
        elif key in _SCHEDULE_ENTRIES:
            out[key] = _schedule_value(algo, zip_file, key, entry, hyper, config_wins)
        elif key in _EMPTY_ENTRIES:
            out[key] = None
        else:
            raise ValueError(
                f"{zip_file}: its data holds a pickled entry {key!r} that this loader does not rebuild, and it "
                f"never unpickles one ({TRUST_NOTE})"
            )
    return out


def load_sb3(
    algo: str,
    zip_file: Path,
    hyper: dict[str, Any],
    observation_space: gym.Space,
    action_space: gym.Space,
    env: Any = None,
    device: str = "cpu",
    config_wins: bool = False,
) -> Any:
    """``algorithms()[algo].load(zip_file, ...)`` without unpickling anything (:func:`safe_custom_objects`); a
    corrupt file raises ValueError naming it."""
    custom = safe_custom_objects(algo, zip_file, observation_space, action_space, hyper, config_wins)
    try:
        return algorithms()[algo].load(zip_file, env=env, device=device, custom_objects=custom)
    except Exception as exc:  # SB3 raises many kinds (zipfile, torch) for a bad file
        raise ValueError(f"corrupt model file {zip_file}: {type(exc).__name__}: {exc}") from exc


def load_model(model_dir: Path) -> tuple[Any, dict[str, Any]]:
    """An SB3 model and its run config from ``model_dir`` (``model.zip`` + ``config.yaml``); a missing or corrupt
    file raises ValueError naming it, as does a model whose spaces or algorithm are not its config's. Nothing of
    the model file is unpickled (:func:`safe_custom_objects`); still, load model files only from trusted sources."""
    model_dir = Path(model_dir)
    cfg = read_model_config(model_dir)
    try:
        env = gym.make(cfg["env_id"], **restored_kwargs(cfg))
    except Exception as exc:
        raise ValueError(f"{model_dir / 'config.yaml'}: its env {cfg['env_id']!r} cannot be made: {exc}") from None
    spaces = env.observation_space, env.action_space
    env.close()
    model = load_sb3(cfg["algo"], model_dir / "model.zip", cfg["resolved_hyperparams"], *spaces)
    return model, cfg


def load_agent(name_or_dir: str | Path) -> Agent:
    """The agent in ``name_or_dir``: a shipped agent's name (``"ppo-continuous"``; a name is never a path) or a
    model directory (a ``Path``, or a string with a separator). ``agent.make_env()`` restores every env option it
    was trained with but where it flies (:data:`NOT_RESTORED`). A missing or corrupt file, a model whose spaces
    or algorithm differ from its config's, raise ValueError naming them.

    SB3 model files are pickles: load them only from trusted sources. This loader unpickles none of a model's
    pickled entries (it rebuilds them from ``config.yaml``, :func:`safe_custom_objects`, and refuses a file with
    others) and reads the weights with ``torch.load(weights_only=True)``."""
    path = agent_dir(name_or_dir)
    model, cfg = load_model(path)
    return Agent(path.name, path, model, cfg["env_id"], restored_kwargs(cfg), cfg)
