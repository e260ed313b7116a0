"""uav-compare end to end on a tiny suite: tables, plots, resumable cache, model-file errors."""

import json

import pytest

from agents.benchmark.cli import main as compare_main
from agents.benchmark.compare import check_models, model_specs
from agents.loader import load_model


def test_compare_quick_end_to_end_and_resume(tmp_path, capsys):
    out = tmp_path / "cmp"
    policies = ["--policies", "isaa", "astar", "fluid", "random"]  # in this process (pools: test_parallel.py)
    argv = ["--quick", "--n", "2", "--out", str(out), "--no-agents", *policies, "--workers", "1"]
    import matplotlib.pyplot as plt

    plt.close("all")
    assert compare_main(argv) == 0
    assert plt.get_fignums() == []  # its figures are closed once saved
    text = capsys.readouterr().out
    assert "| policy | episodes | success (95 % CI)" in text and "| isaa | 2 | 1.00 [1.00, 1.00] | 1.00" in text
    for name in ("report.md", "report.csv", "records.jsonl", "bars.png", "trajectories.png"):
        assert (out / name).is_file(), name
    lines = (out / "records.jsonl").read_text().splitlines()
    assert len(lines) == 8 and {json.loads(x)["policy"] for x in lines} == {"isaa", "astar", "fluid", "random"}
    # an interrupted append leaves a torn last line: the rerun drops it and recomputes only that record
    (out / "records.jsonl").write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:20])
    assert compare_main(argv) == 0
    again = (out / "records.jsonl").read_text().splitlines()
    assert len(again) == 8 and again[:7] == lines[:7]
    # a policy whose fingerprint changed (a retrained model, another version) is recomputed, not reused
    # (the records are marked, so that the recomputed ones show; the file is kept in the table's order)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["policies"]["astar"] = "sha256:stale"
    (out / "manifest.json").write_text(json.dumps(manifest))
    marked = [json.dumps({**json.loads(x), "steps": -1}) for x in again]
    (out / "records.jsonl").write_text("\n".join(marked) + "\n")
    assert compare_main(argv) == 0
    third = [json.loads(x) for x in (out / "records.jsonl").read_text().splitlines()]
    assert [r["policy"] for r in third] == ["isaa", "isaa", "astar", "astar", "fluid", "fluid", "random", "random"]
    assert [r["policy"] for r in third if r["steps"] != -1] == ["astar", "astar"]


def test_missing_or_corrupt_model_files_are_named(tmp_path, capsys):
    bad = tmp_path / "models" / "ppo-broken"
    bad.mkdir(parents=True)
    with pytest.raises(ValueError, match=r"missing model file .*ppo-broken/config.yaml"):
        load_model(bad)
    (bad / "config.yaml").write_text("config:\n  algo: ppo\n  env_id: UAVTerrain-v0\n")
    (bad / "model.zip").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match=r"corrupt model file .*ppo-broken/model.zip"):
        check_models(model_specs(tmp_path / "models"))
    argv = ["--quick", "--n", "1", "--out", str(tmp_path / "o"), "--models", str(tmp_path / "models")]
    assert compare_main(argv) == 2
    assert "corrupt model file" in capsys.readouterr().err


def test_shipped_agents_load_and_act():
    import gymnasium as gym

    specs = model_specs()
    assert {s.name for s in specs} >= {"ppo-continuous", "maskable-ppo-discrete"}
    for spec in specs:
        model = spec.build()
        env = gym.make(spec.env_id, scenario="eaco-simple", **spec.env_kwargs)  # its training observation
        obs, _ = env.reset(seed=0)
        action, _ = model.predict(obs, deterministic=True)
        assert env.action_space.contains(action if action.ndim else int(action))


def test_shielded_rows_fly_the_same_model_with_the_shield():
    plain = {s.name: s for s in model_specs()}
    specs = {s.name: s for s in model_specs(shield_legs=3)}
    continuous = sorted(n for n, s in plain.items() if s.env_id == "UAVTerrain-v0")
    assert continuous and set(specs) == set(plain) | {f"{n}+shield" for n in continuous}
    for n in continuous:
        shielded = specs[f"{n}+shield"]
        assert shielded.env_kwargs == {**plain[n].env_kwargs, "shield_legs": 3}
        assert shielded.build() is plain[n].build() and shielded.fingerprint != plain[n].fingerprint
    with pytest.raises(ValueError, match=r"shield_legs=-1 must be an integer in \[0, 20\]"):
        model_specs(shield_legs=-1)


def test_the_first_episode_of_a_policy_in_a_process_is_flown_warm(monkeypatch):
    """Compilation is not timed: a process flies each policy once untimed before its first record."""
    import agents.benchmark.compare as cmp
    from agents.benchmark.suites import suite

    [spec] = [s for s in cmp.planner_specs() if s.name == "isaa"]
    entry = suite("quick", n=1)[0]
    calls = []
    real = cmp.evaluate_policy_on_suite
    flown = []

    def counting(*a, **k):
        calls.append(k.get("paths") is not None)
        flown.append(a[2][0].scenario)
        return real(*a, **k)

    monkeypatch.setattr(cmp, "evaluate_policy_on_suite", counting)
    monkeypatch.setattr(cmp, "_WARM", set())
    job = cmp.EpisodeJob(spec, entry, 0, 1.0)
    record, _ = cmp.run_episode_job(job)
    assert calls == [False, True]  # the warm-up (no paths kept), then the timed episode
    assert flown[0] is not entry.scenario and flown[1] is entry.scenario  # the warm-up caches nothing for it
    cmp.run_episode_job(job)
    assert calls == [False, True, True]
    assert record.planning_s < 1.0  # warm: ISAA plans a quick-suite window in milliseconds
