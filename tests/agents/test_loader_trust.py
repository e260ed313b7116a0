"""The loader trusts no pickle: a crafted model.zip runs nothing (its pickled entries are rebuilt from config.yaml,
never unpickled; an entry it does not rebuild is refused), an agent's name never reaches outside the shipped
models, and a model of other spaces or another algorithm than its config's is named at load, not at the first
step."""

from __future__ import annotations

import base64
import json
import os
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.loader import MODELS_DIR, TRUST_NOTE, load_agent, load_model


class Payload:
    """Unpickling this touches ``marker`` (what a crafted model file would do with ``os.system``)."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def crafted(tmp_path: Path, agent: str, marker: Path, keys: tuple[str, ...], extra: str | None = None) -> Path:
    """A copy of a shipped agent whose model.zip's pickled entries ``keys`` (and an ``extra`` one) hold the
    payload."""
    d = tmp_path / f"crafted-{agent}"
    shutil.copytree(MODELS_DIR / agent, d)
    src = d / "model.zip"
    with zipfile.ZipFile(src) as z:
        members = {n: z.read(n) for n in z.namelist()}
    data = json.loads(members["data"])
    evil = base64.b64encode(pickle.dumps(Payload(marker))).decode()
    for key in keys:
        data[key] = {**data[key], ":serialized:": evil}
    if extra is not None:
        data[extra] = {":type:": "<class 'object'>", ":serialized:": evil}
    members["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(src, "w") as z:
        for n, b in members.items():
            z.writestr(n, b)
    return d


def test_a_crafted_model_zip_runs_nothing_and_loads(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    keys = ("policy_class", "observation_space", "action_space", "lr_schedule", "clip_range", "_last_obs")
    d = crafted(tmp_path, "ppo-continuous", marker, keys)
    agent = load_agent(d)
    assert not marker.exists(), "the model file's payload ran"
    plain = load_agent("ppo-continuous")
    obs = np.zeros(agent.model.observation_space.shape, dtype=np.float32)
    assert np.array_equal(
        agent.model.predict(obs, deterministic=True)[0], plain.model.predict(obs, deterministic=True)[0]
    )


def test_a_pickled_entry_the_loader_does_not_rebuild_is_refused_unrun(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    d = crafted(tmp_path, "maskable-ppo-discrete", marker, (), extra="evil")
    with pytest.raises(ValueError, match=r"pickled entry 'evil' that this loader does not rebuild"):
        load_agent(d)
    assert not marker.exists()


def test_uav_compare_reads_only_the_models_it_flies(tmp_path: Path) -> None:
    """``uav-compare --models DIR --policies isaa``: a crafted model in DIR is not even opened."""
    from agents.benchmark.cli import main

    marker = tmp_path / "pwned"
    models = tmp_path / "models"
    models.mkdir()
    d = crafted(tmp_path, "maskable-ppo-discrete", marker, (), extra="evil")
    shutil.move(d, models / "evil-agent")
    argv = ["--quick", "--n", "1", "--out", str(tmp_path / "o"), "--models", str(models), "--policies", "random"]
    assert main(argv) == 0
    assert not marker.exists()
    assert main([*argv[:-1], "evil-agent"]) == 2  # flown: refused, still unrun
    assert not marker.exists()


@pytest.mark.parametrize("name", ["../../x", "../models/ppo-continuous", "./ppo-continuous"])
def test_a_name_is_not_a_path(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match=r"no such model directory"):
        load_agent(name)


@pytest.mark.parametrize("bad", [None, "", "  ", 3])
def test_no_name_is_refused(bad: object) -> None:
    with pytest.raises(ValueError, match=r"must be a shipped agent's name \[.*'ppo-continuous'.*\] or a model dir"):
        load_agent(bad)  # type: ignore[arg-type]


def _edit_config(d: Path, **changes: object) -> None:
    record = yaml.safe_load((d / "config.yaml").read_text())
    for k, v in changes.items():
        if k == "env_kwargs":
            record["config"]["env_kwargs"] = v
        else:
            record["config"][k] = v
    (d / "config.yaml").write_text(yaml.safe_dump(record))


def test_a_model_that_is_not_its_configs_is_named_at_load(tmp_path: Path) -> None:
    d = tmp_path / "a"
    shutil.copytree(MODELS_DIR / "ppo-continuous", d)
    _edit_config(d, env_kwargs={"patch_size": 7, "alt_scale_m": 200.0})
    with pytest.raises(ValueError, match=r"trained on an observation space .* of shape \[.*\]; the env of its config"):
        load_model(d)
    shutil.copytree(MODELS_DIR / "ppo-continuous", d, dirs_exist_ok=True)
    _edit_config(d, env_id="UAVTerrainDiscrete-v0")
    with pytest.raises(ValueError, match=r"action space"):
        load_model(d)
    shutil.copytree(MODELS_DIR / "maskable-ppo-discrete", d, dirs_exist_ok=True)
    _edit_config(d, algo="ppo")
    with pytest.raises(ValueError, match=r"its policy comes from sb3_contrib.*trained with another algorithm"):
        load_model(d)
    shutil.copytree(MODELS_DIR / "ppo-continuous", d, dirs_exist_ok=True)
    _edit_config(d, env_kwargs=["alt_scale_m", 200.0])
    with pytest.raises(ValueError, match=r"env_kwargs=\['alt_scale_m', 200.0\] must be a mapping"):
        load_model(d)


def test_the_trust_note_is_in_the_docs_and_help(capsys: pytest.CaptureFixture[str]) -> None:
    import agents.loader
    from agents.benchmark.cli import main

    assert "load them only from trusted sources" in (agents.loader.load_agent.__doc__ or "")
    assert "pickles" in TRUST_NOTE and "trusted sources" in TRUST_NOTE
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert "pickles" in readme and "trusted sources" in readme
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "trusted sources" in " ".join(capsys.readouterr().out.split())


def _lambda_schedule_model(tmp_path: Path, marker: Path, keep_config_rates: bool) -> Path:
    """A copy of ppo-continuous saved by SB3 with lambda schedules of the progress (learning rate and clip range)
    that also touch ``marker`` when called; without ``keep_config_rates`` its config.yaml has no such numbers."""
    from stable_baselines3.common.utils import FloatSchedule

    d = tmp_path / f"lambda-{keep_config_rates}"
    shutil.copytree(MODELS_DIR / "ppo-continuous", d)
    model = load_agent(d).model

    def rate(progress: float) -> float:
        marker.touch()
        return 3e-4 * progress

    model.learning_rate = rate  # as PPO(..., learning_rate=rate, clip_range=lambda ...) and its _setup_model
    model.clip_range = FloatSchedule(lambda progress: 0.2 * progress)
    model._setup_lr_schedule()
    model.save(d / "model.zip")
    with zipfile.ZipFile(d / "model.zip") as z:
        data = json.loads(z.read("data"))
    assert data["learning_rate"][":type:"] == "<class 'function'>"
    assert "lambda" in data["clip_range"]["value_schedule"]
    if not keep_config_rates:
        record = yaml.safe_load((d / "config.yaml").read_text())
        for part in (record.get("resolved_hyperparams") or {}, record["config"].get("hyperparams") or {}):
            part.pop("learning_rate", None)
            part.pop("clip_range", None)
        (d / "config.yaml").write_text(yaml.safe_dump(record))
    return d


@pytest.mark.parametrize("keep_config_rates", [True, False])
def test_a_model_with_lambda_schedules_loads_with_constants_and_a_warning(tmp_path: Path, keep_config_rates) -> None:
    marker = tmp_path / "schedule-called"
    d = _lambda_schedule_model(tmp_path, marker, keep_config_rates)
    hyper = yaml.safe_load((d / "config.yaml").read_text()).get("resolved_hyperparams") or {}
    source = "config.yaml's hyperparameters" if keep_config_rates else "ppo's default"
    with pytest.warns(UserWarning) as caught:
        agent = load_agent(d)
    said = [str(w.message) for w in caught]
    for key in ("learning_rate", "clip_range"):
        assert any(f"its {key} is a schedule that is not a constant" in m and f"({source})" in m for m in said), said
    assert not marker.exists(), "the pickled schedule was unpickled and called"
    lr = float(hyper["learning_rate"]) if keep_config_rates else 3e-4
    clip = float(hyper.get("clip_range", 0.2)) if keep_config_rates else 0.2
    assert agent.model.learning_rate == lr and agent.model.lr_schedule(0.5) == lr
    assert agent.model.clip_range(0.5) == clip
    plain = load_agent("ppo-continuous")
    obs = np.random.default_rng(0).uniform(-1, 1, agent.model.observation_space.shape).astype(np.float32)
    np.testing.assert_array_equal(
        agent.model.predict(obs, deterministic=True)[0], plain.model.predict(obs, deterministic=True)[0]
    )


def test_a_resume_still_refuses_a_lambda_schedule_without_a_number_in_its_config(tmp_path: Path) -> None:
    from agents.loader import load_sb3, read_model_config

    d = _lambda_schedule_model(tmp_path, tmp_path / "schedule-called", keep_config_rates=False)
    cfg = read_model_config(d)
    cfg["resolved_hyperparams"].pop("learning_rate", None)
    spaces = load_agent("ppo-continuous").model.observation_space, load_agent("ppo-continuous").model.action_space
    with pytest.raises(ValueError, match=r"its learning_rate is a pickled schedule that is not a constant"):
        load_sb3("ppo", d / "model.zip", cfg["resolved_hyperparams"], *spaces, config_wins=True)
