"""``uav-train``: train an SB3 agent from the YAML configs (``--seeds`` for one run per seed, in a local process
pool with ``--workers N`` or as Ray tasks with ``--ray ADDRESS``).

Examples: ``uav-train --algo ppo --env UAVTerrain-v0 --timesteps 200000 --out runs/ppo``;
``uav-train --algo maskable_ppo --env UAVTerrainDiscrete-v0 --shaping bestcost-field --timesteps 200000
--seeds 0-2 --workers 2 --out runs/mppo`` (three seeds, two at a time, into ``runs/mppo/seed_<k>/``).
Each example is run by ``tests/scripts/test_help_examples.py``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tqdm import tqdm

from agents.cli_args import add_parallel_arguments
from agents.parallel import MissingExtraError
from uav_env.io.cli_args import parse_key_values
from uav_env.io.cli_errors import check_writable, one_line

if TYPE_CHECKING:
    from agents.training.config import TrainConfig


def main(argv: list[str] | None = None) -> int:
    from agents.loader import algorithms
    from agents.training.config import DEVICES, ENV_IDS, SHAPINGS, VEC_LAYOUTS, TrainConfig
    from agents.training.outputs import export_run
    from agents.training.run import train

    p = argparse.ArgumentParser(
        prog="uav-train", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--algo", required=True, choices=sorted(algorithms()))
    p.add_argument("--env", required=True, choices=ENV_IDS)
    p.add_argument("--shaping", choices=SHAPINGS, help="potential-based reward shaping from a planner")
    p.add_argument("--bc", metavar="PLANNER", help="pre-train by behaviour cloning on this planner's rollouts")
    p.add_argument("--bc-episodes", type=int, default=20, help="demonstration episodes (and per DAgger round)")
    p.add_argument("--dagger-rounds", type=int, default=0, help="rounds of DAgger after cloning (needs --bc)")
    p.add_argument("--bc-epochs", type=int, default=10, help="passes over the demonstrations at each cloning")
    p.add_argument(
        "--bc-scenarios",
        type=int,
        default=0,
        help="cycle the cloning's episodes over this many scenarios drawn once (each expert field computed once)",
    )
    p.add_argument(
        "--bc-expert",
        choices=("plan", "cost-to-go"),
        help="who labels the states: the planner's plan (replanned 200 m off it; the continuous env's default) or "
        "the planner's exact cost-to-go field from every state (the discrete env's default for isaa)",
    )
    p.add_argument(
        "--init-from",
        metavar="AGENT",
        help="fine-tune: start from this model's policy weights (a shipped agent's name or a model directory with "
        "model.zip and config.yaml); its algorithm and spaces must be the run's",
    )
    p.add_argument("--timesteps", type=int, required=True)
    seeds = p.add_mutually_exclusive_group()
    seeds.add_argument("--seed", type=int, default=0, help="the seed of a single run in --out")
    seeds.add_argument(
        "--seeds",
        metavar="SPEC",
        help="one run per seed into --out/seed_<k>/ (e.g. 0-9 or 0-2,5); finished runs "
        "are skipped and interrupted ones resume",
    )
    add_parallel_arguments(p, "training runs (with --seeds)")
    p.add_argument("--out", type=Path, required=True, help="run directory (config, curve, checkpoints, model)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in --out from its last checkpoint (a model.zip is a pickle: resume only runs you "
        "trust; its pickled entries are rebuilt, not unpickled)",
    )
    p.add_argument("--eval-freq", type=int, default=10_000, help="timesteps between validation evaluations")
    p.add_argument("--eval-scenarios", type=int, default=5)
    p.add_argument("--checkpoint-freq", type=int, default=10_000)
    p.add_argument("--hyper", action="append", default=[], metavar="KEY=VALUE", help="hyperparameter override")
    p.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="gym.make option")
    w = p.add_argument_group("training in wind (shorthands for --env-kwarg)")
    w.add_argument(
        "--wind",
        metavar="LOW-HIGH",
        help="the pool draws a wind of LOW to HIGH m/s at 10 m from any direction (generator wind: speed_mps)",
    )
    w.add_argument(
        "--turbulence",
        metavar="SEV[,SEV...]",
        help="Dryden turbulence: a severity (light, moderate, severe), or several, one drawn per episode",
    )
    w.add_argument("--objective", metavar="KIND", help="every pooled scenario flies under it (isaa, time, energy)")
    p.add_argument("--export", type=Path, metavar="DIR", help="copy model, config and curve here when done")
    p.add_argument(
        "--vec",
        choices=VEC_LAYOUTS,
        default="native",
        help="native: the compiled vector env over a scenario pool, "
        "shaping in the kernel (default); dummy: SB3's DummyVecEnv over single envs (the old layout)",
    )
    p.add_argument("--device", choices=DEVICES, default="cpu", help="torch device (auto: CUDA where there is one)")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    try:
        cfg = TrainConfig(
            algo=args.algo,
            env_id=args.env,
            timesteps=args.timesteps,
            seed=args.seed,
            env_kwargs=weather_kwargs(args, parse_key_values(args.env_kwarg, "--env-kwarg")),
            shaping=args.shaping,
            bc=args.bc,
            bc_episodes=args.bc_episodes,
            dagger_rounds=args.dagger_rounds,
            bc_expert=args.bc_expert,
            bc_epochs=args.bc_epochs,
            bc_scenarios=args.bc_scenarios,
            eval_freq=args.eval_freq,
            eval_scenarios=args.eval_scenarios,
            checkpoint_freq=args.checkpoint_freq,
            hyperparams=parse_key_values(args.hyper, "--hyper"),
            vec=args.vec,
            device=args.device,
            init_from=args.init_from,
        )
        check_writable(args.out, "--out", directory=True)  # before minutes of training, not after
        if args.export:
            check_writable(args.export, "--export", directory=True)
            if args.export.resolve() == args.out.resolve():
                raise ValueError(
                    f"--export {str(args.export)!r} is the run directory --out: the export would replace the run's "
                    "final model.zip by its best one; export to another directory"
                )
            probe_directory(args.export, "--export")
        if args.seeds is not None:
            return _train_seeds(cfg, args)
        if args.workers is not None or args.ray is not None:
            raise ValueError("--workers and --ray run several seeds: give --seeds (e.g. --seeds 0-4)")
        print(f"training {cfg.algo} on {cfg.env_id}, seed {cfg.seed}, {cfg.timesteps} timesteps -> {args.out}")
        from agents.parallel import single_threaded

        with single_threaded():  # one torch thread (the update's: the config's torch_threads), as --seeds runs
            final = train(cfg, args.out, resume=args.resume, progress_bar=not args.no_progress)
        if args.export:
            export_run(args.out, args.export)
            print(f"exported the model, config and learning curve to {args.export}")
    except (ValueError, OSError, MissingExtraError) as exc:  # a user's error: one line (as user_errors_exit_2)
        print(f"uav-train: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except ConnectionError as exc:  # no Ray cluster at --ray
        print(f"error: --ray {args.ray}: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {final}")
    return 0


def weather_kwargs(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """``env_kwargs`` with the shorthands ``--wind``, ``--turbulence`` and ``--objective`` merged in (the wind and
    the objective into the ``generator`` overrides); a shorthand given beside the same ``--env-kwarg`` is an
    error naming both."""
    out = dict(env_kwargs)
    gen = dict(out.get("generator") or {})
    if args.wind is not None:
        low, sep, high = args.wind.partition("-")
        try:
            speeds = (float(low), float(high if sep else low))
        except ValueError:
            raise ValueError(f"--wind {args.wind!r} must be LOW-HIGH m/s (e.g. 0-15)") from None
        if "wind" in gen:
            raise ValueError("--wind and --env-kwarg generator={'wind': ...} both set the wind: give one")
        gen["wind"] = {"speed_mps": speeds}
    if args.objective is not None:
        if "objective" in gen:
            raise ValueError("--objective and --env-kwarg generator={'objective': ...} both set it: give one")
        gen["objective"] = args.objective
    if gen:
        out["generator"] = gen
    if args.turbulence is not None:
        if "turbulence" in out:
            raise ValueError("--turbulence and --env-kwarg turbulence=... both set it: give one")
        sev = tuple(v.strip() for v in args.turbulence.split(","))
        out["turbulence"] = sev[0] if len(sev) == 1 else sev
    return out


def probe_directory(path: Path, flag: str) -> None:
    """Make (and remove) a probe folder in ``path`` or its nearest existing ancestor, so that a folder the system
    will not let us write (``/proc/x``, where the permission bits say yes) is an error naming ``flag`` before
    training, not after. Leaves nothing behind."""
    import shutil
    import tempfile

    where = path
    while not where.exists() and where != where.parent:
        where = where.parent
    try:
        shutil.rmtree(tempfile.mkdtemp(dir=where, prefix=".uav-train-probe-"))
    except OSError as exc:
        raise ValueError(f"{flag} {str(path)!r} cannot be written: {exc.strerror or exc}") from None


def _train_seeds(cfg: TrainConfig, args: argparse.Namespace) -> int:
    """``uav-train --seeds``: one run per seed (errors propagate to ``train_main``)."""
    from agents.parallel import default_workers
    from agents.training.seeds import parse_seeds, seed_dir, train_seeds

    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as exc:
        raise ValueError(f"--seeds: {exc}") from None
    if args.export:
        raise ValueError("--export copies one run: use it with --seed, or export_run() a seed_<k> directory")
    where = f"Ray at {args.ray}" if args.ray else f"{args.workers or default_workers(len(seeds))} worker(s)"
    print(f"training {cfg.algo} on {cfg.env_id}, seeds {seeds}, {cfg.timesteps} timesteps each, on {where}")
    bar = tqdm(total=len(seeds), desc="runs", unit="run", disable=args.no_progress)

    def done(seed: int, path: Path) -> None:
        bar.update(1)
        bar.set_postfix_str(f"seed {seed}")

    try:
        finals = train_seeds(cfg, seeds, args.out, workers=args.workers, ray_address=args.ray, on_done=done)
    finally:
        bar.close()
    for seed, final in zip(seeds, finals, strict=True):
        print(f"seed {seed}: {final}")
    print(f"wrote {len(finals)} runs under {args.out} ({seed_dir(args.out, seeds[0]).name}, ...)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
