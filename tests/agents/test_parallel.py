"""Jobs beyond one process: the comparison and multi-seed training give the same results in this process, in a
local process pool and on a local Ray (timings aside), resume, and report bad input by name."""

import csv
import json
import os
import pickle
import sys

import numpy as np
import pytest

from agents.benchmark.cli import main as compare_main
from agents.benchmark.compare import model_specs, planner_specs, run_comparison
from agents.benchmark.records import EpisodeRecord
from agents.benchmark.suites import suite
from agents.loader import algorithms
from agents.parallel import JobRunner, MissingExtraError, run_jobs, single_threaded
from agents.training.cli import main as train_main
from agents.training.config import TrainConfig
from agents.training.run import train
from agents.training.seeds import parse_seeds, seed_dir, train_seeds

TIMINGS = ("decision_s", "planning_s")  # the wall-time fields of EpisodeRecord
CHEAP = ("isaa", "astar", "fluid", "random")


def _no_timings(records):
    """Records as JSON dicts without their timing fields (NaN written as a string, so that == compares it)."""
    out = []
    for r in records:
        d = json.loads(r.to_json() if isinstance(r, EpisodeRecord) else r)
        out.append({k: v for k, v in d.items() if k not in TIMINGS})
    return out


def _file_records(out):
    return _no_timings((out / "records.jsonl").read_text().splitlines())


@pytest.fixture(scope="module")
def cheap():
    """Two quick scenarios, four cheap planners and one shipped agent (its spec loads the model in the worker)."""
    specs = [s for s in planner_specs() if s.name in CHEAP] + [s for s in model_specs() if s.name == "ppo-continuous"]
    return suite("quick", n=2), specs


def _square(x):
    return x * x


def _fail_on_three(x):
    if x == 3:
        raise ValueError("job 3 failed")
    return x


# ------------------------------------------------------------------ parsing and the executor


def test_parse_seeds_ranges_and_lists():
    assert parse_seeds("0-9") == list(range(10))
    assert parse_seeds("0-2,5") == [0, 1, 2, 5]
    assert parse_seeds("7") == [7] and parse_seeds("3, 1") == [3, 1]
    for bad, why in [("0-x", "'0-x' is not a seed or a range"), ("5-2", "runs backwards"), ("", "is not a seed"),
                     ("0-2,1", r"seed\(s\) \[1\] more than once"), ("-1", "is not a seed")]:  # fmt: skip
        with pytest.raises(ValueError, match=why) as info:
            parse_seeds(bad)
        assert f"seeds={bad!r}" in str(info.value) and "'0-2,5'" in str(info.value)


def test_train_cli_reports_a_bad_seed_spec_by_value(tmp_path, capsys):
    base = ["--algo", "ppo", "--env", "UAVTerrain-v0", "--timesteps", "64", "--out", str(tmp_path)]
    assert train_main([*base, "--seeds", "0-x"]) == 2
    err = capsys.readouterr().err
    assert "--seeds" in err and "'0-x'" in err and "e.g. '0-9'" in err
    assert train_main([*base, "--workers", "2"]) == 2 and "give --seeds" in capsys.readouterr().err
    assert train_main([*base, "--seeds", "0-1", "--export", str(tmp_path / "x")]) == 2
    with pytest.raises(SystemExit):
        train_main([*base, "--seeds", "0-1", "--workers", "0"])
    assert "'0' is not an integer >= 1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        train_main([*base, "--seed", "1", "--seeds", "0-1"])
    assert not list(tmp_path.iterdir())  # nothing ran


def test_executor_keeps_job_order_and_raises_the_first_failure():
    seen = []
    assert run_jobs(_square, [3, 1, 2], on_result=lambda k, r: seen.append((k, r))) == [9, 1, 4]
    assert seen == [(0, 9), (1, 1), (2, 4)]
    with pytest.raises(ValueError, match="workers=0 must be an integer >= 1"):
        run_jobs(_square, [1], workers=0)
    with pytest.raises(ValueError, match="start_method='thread' is not one of"):
        JobRunner(start_method="thread")
    with pytest.raises(ValueError, match="job 3 failed"):
        run_jobs(_fail_on_three, [1, 2, 3, 4])
    with JobRunner(workers=2) as runner:  # one pool, two batches
        assert runner.map(_square, range(5)) == [0, 1, 4, 9, 16]
        with pytest.raises(ValueError, match="job 3 failed"):
            runner.map(_fail_on_three, [3, 5])


def test_a_missing_ray_names_the_extra(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(MissingExtraError, match=r"pip install \"uav-terrain-gym\[ray\]\""):
        run_jobs(_square, [1], ray_address="auto")
    argv = ["--quick", "--n", "1", "--out", str(tmp_path), "--no-agents", "--policies", "random", "--ray", "auto"]
    assert compare_main(argv) == 2 and "uav-terrain-gym[ray]" in capsys.readouterr().err


def test_single_threaded_restores_the_torch_thread_count():
    import torch

    before = torch.get_num_threads()
    with single_threaded():
        assert torch.get_num_threads() == 1
    assert torch.get_num_threads() == before


def test_policy_specs_pickle_and_ompl_planners_are_included_when_present():
    import planners

    specs = planner_specs() + model_specs()
    for spec in pickle.loads(pickle.dumps(specs)):
        assert spec.build() is not None
    ompl = sorted(n for n in planners.available() if n.startswith("ompl-") and not n.endswith("-blind"))
    names = [s.name for s in planner_specs()]
    assert [n for n in names if n.startswith("ompl-")] == ompl  # none when OMPL is not installed
    windy = [s.name for s in planner_specs(windy=True)]
    assert [n for n in windy if n.startswith("ompl-") and n.endswith("-blind")] == [f"{n}-blind" for n in ompl]
    assert names[-1] == "random"


# ------------------------------------------------------------------ the comparison


def test_compare_gives_the_same_records_in_a_pool_and_resumes(tmp_path, cheap):
    entries, specs = cheap
    p1, p2 = {}, {}
    serial = run_comparison(entries, specs, tmp_path / "w1", workers=1, paths=p1)
    pooled = run_comparison(entries, specs, tmp_path / "w2", workers=2, paths=p2)
    assert len(serial) == len(specs) * len(entries)
    assert [(r.policy, r.scenario) for r in serial] == [(s.name, e.id) for s in specs for e in entries]
    assert _no_timings(pooled) == _no_timings(serial)
    assert _file_records(tmp_path / "w2") == _file_records(tmp_path / "w1") == _no_timings(serial)
    assert sorted(p2) == sorted(p1) and len(p1) == len(serial)
    for key, path in p1.items():
        np.testing.assert_array_equal(p2[key], path)
    # interrupted: two records missing and a torn last line; the pool recomputes exactly those, the others are
    # reused as they were (timings included)
    lines = (tmp_path / "w2" / "records.jsonl").read_text().splitlines()
    (tmp_path / "w2" / "records.jsonl").write_text("\n".join(lines[:-3]) + "\n" + lines[-3][:25])
    again = run_comparison(entries, specs, tmp_path / "w2", workers=2)
    assert (tmp_path / "w2" / "records.jsonl").read_text().splitlines()[:-3] == lines[:-3]
    assert _no_timings(again) == _no_timings(serial)


def test_compare_cli_with_workers_writes_the_report(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = ["--quick", "--n", "1", "--out", str(out), "--no-agents", "--policies", "astar", "random", "--workers", "2"]
    assert compare_main(argv) == 0
    assert "| astar | 1 | 1.00" in capsys.readouterr().out
    with open(out / "report.csv") as f:
        assert [r["policy"] for r in csv.DictReader(f)] == ["astar", "random"]
    assert (out / "trajectories.png").is_file()  # the flown paths came back from the workers
    with pytest.raises(SystemExit):
        compare_main([*argv, "--ray", "auto"])  # one backend at a time


# ------------------------------------------------------------------ multi-seed training

ENV = {"scenario": "eaco-simple", "max_steps": 40}


def _tiny(seed=0, **kw):
    hp = {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 2}
    kw = {"eval_freq": 128, "eval_scenarios": 1, "checkpoint_freq": 128, **kw}
    return TrainConfig(algo="ppo", env_id="UAVTerrain-v0", timesteps=256, seed=seed, env_kwargs=ENV, hyperparams=hp,
                       **kw)  # fmt: skip


def _params(path):
    model = algorithms()["ppo"].load(path, device="cpu")
    return np.concatenate([p.detach().numpy().ravel() for p in model.policy.parameters()])


def _curve(run_dir):
    """The learning curve without its wall-clock column (the only field that may differ between equal runs)."""
    import csv

    with open(run_dir / "learning_curve.csv") as f:
        return [{k: v for k, v in row.items() if k != "wall_s"} for row in csv.DictReader(f)]


def test_train_seeds_in_a_pool_match_serial_runs_and_resume(tmp_path):
    finals = train_seeds(_tiny(), [0, 1], tmp_path / "multi", workers=2)
    assert finals == [seed_dir(tmp_path / "multi", k) / "model.zip" for k in (0, 1)]
    with single_threaded():  # as every job runs
        serial = [train(_tiny(seed=k), tmp_path / f"serial_{k}") for k in (0, 1)]
    for k, (a, b) in enumerate(zip(finals, serial, strict=True)):
        assert _curve(a.parent) == _curve(b.parent)
        np.testing.assert_array_equal(_params(a), _params(b))
        assert _params(a).size and (k == 0 or not np.array_equal(_params(a), _params(finals[0])))
    # finished runs are skipped; an interrupted one resumes from its checkpoint
    stamp = [os.stat(p).st_mtime_ns for p in finals]
    done = []
    assert train_seeds(_tiny(), [0, 1], tmp_path / "multi", on_done=lambda k, p: done.append(k)) == finals
    assert [os.stat(p).st_mtime_ns for p in finals] == stamp and done == [0, 1]
    finals[1].unlink()
    assert train_seeds(_tiny(), [0, 1], tmp_path / "multi") == finals
    assert os.stat(finals[0]).st_mtime_ns == stamp[0] and finals[1].is_file()
    assert algorithms()["ppo"].load(finals[1]).num_timesteps == 256
    # a directory holding another run is refused, naming what differs
    with pytest.raises(ValueError, match=r"seed_0 holds another run: its config.yaml differs in \['eval_scenarios'\]"):
        train_seeds(_tiny(eval_scenarios=2), [0], tmp_path / "multi")


# ------------------------------------------------------------------ Ray


@pytest.fixture
def local_ray():
    ray = pytest.importorskip("ray")
    ray.init(address="local", num_cpus=2, include_dashboard=False, object_store_memory=100 * 1024**2)
    yield ray
    ray.shutdown()


@pytest.mark.slow
def test_ray_gives_the_same_records_and_runs(tmp_path, cheap, local_ray):
    entries, specs = cheap
    serial = run_comparison(entries, specs, tmp_path / "w1", workers=1)
    p_ray = {}
    on_ray = run_comparison(entries, specs, tmp_path / "ray", ray_address="local", paths=p_ray)
    assert _no_timings(on_ray) == _no_timings(serial)
    assert _file_records(tmp_path / "ray") == _no_timings(serial) and len(p_ray) == len(serial)
    assert local_ray.is_initialized()  # a Ray started by the caller is left running
    finals = train_seeds(_tiny(), [0, 1], tmp_path / "multi", ray_address="local")
    with single_threaded():
        serial_runs = [train(_tiny(seed=k), tmp_path / f"serial_{k}") for k in (0, 1)]
    for a, b in zip(finals, serial_runs, strict=True):
        assert _curve(a.parent) == _curve(b.parent)
        np.testing.assert_array_equal(_params(a), _params(b))
