"""Benchmark training throughput: env-steps/s of ``uav-train`` in steady state for the old layout (``--vec
dummy``: DummyVecEnv over single envs, Python shaping wrappers) and the new one (``--vec native``: the compiled
vector env over a scenario pool, shaping in the kernel), PPO and MaskablePPO, with and without ``bestcost-field``
shaping, beside SB3's PPO on CartPole-v1 (8 DummyVecEnv envs, n_steps 256, batch 256, 10 epochs) in the same run.
Each case times ``--steps`` env steps after ``--warmup`` (evaluation off; random jacksboro scenarios). Targets
(issue 16): PPO native with shaping >= 5 x CartPole, MaskablePPO native >= 4 x. Writes the table to ``--out``
(default ``docs/results/training.md``) with the command, date and machine. Example:

    python scripts/bench_train.py --steps 100000 --warmup 20000

``--wind``: training in wind instead (issue 28, target >= 4 x CartPole for PPO): the native cases over a pool that
draws a wind of 0-15 m/s (:data:`WIND`: sheared, with its slope wind), moderate turbulence, discrete gusts, the
wind sensor on and the flight-time objective, beside the same PPO case in still air; the table goes to
``docs/results/training_wind.md``.

``--isaa-field``: native MaskablePPO shaped by ISAA's exact cost-to-go (``isaa-field``, issue 27: target 12,000
env-steps/s) beside the same case with ``bestcost-field``, both on the shipped isaa-field recipe's pool (64 worlds,
4 refreshed a rollout); the table goes to ``docs/results/training_isaa_field.md``.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import tempfile
from pathlib import Path

from tqdm import tqdm

from agents.training.config import TrainConfig
from agents.training.throughput import cartpole_throughput, training_throughput
from uav_env.io.atomic import atomic_path

CASES = (  # (algo, env id, layout, shaping)
    ("ppo", "UAVTerrain-v0", "dummy", "bestcost-field"),
    ("ppo", "UAVTerrain-v0", "native", None),
    ("ppo", "UAVTerrain-v0", "native", "bestcost-field"),
    ("maskable_ppo", "UAVTerrainDiscrete-v0", "dummy", "bestcost-field"),
    ("maskable_ppo", "UAVTerrainDiscrete-v0", "native", None),
    ("maskable_ppo", "UAVTerrainDiscrete-v0", "native", "bestcost-field"),
)
WIND_CASES = (  # (algo, env id, layout, shaping, in wind)
    ("ppo", "UAVTerrain-v0", "native", "bestcost-field", False),
    ("ppo", "UAVTerrain-v0", "native", None, True),
    ("ppo", "UAVTerrain-v0", "native", "bestcost-field", True),
    ("maskable_ppo", "UAVTerrainDiscrete-v0", "native", "bestcost-field", True),
)
ISAA_FIELD_CASES = (  # (algo, env id, layout, shaping, in wind)
    ("maskable_ppo", "UAVTerrainDiscrete-v0", "native", "bestcost-field", False),
    ("maskable_ppo", "UAVTerrainDiscrete-v0", "native", "isaa-field", False),
)
WIND = {  # the env options of the --wind cases
    "generator": {"wind": {"speed_mps": (0.0, 15.0)}, "objective": "time"},
    "turbulence": "moderate",
    "gusts": {"rate_per_min": 2.0, "amplitude_mps": (2.0, 8.0)},
    "wind_sensor": True,
}
# The old layout keeps the hyperparameters it was tuned with (8 envs, n_steps 256, batch 256, 10 epochs).
OLD = {"n_envs": 8, "n_steps": 256, "batch_size": 256, "n_epochs": 10}
# --sweep: the layouts tried for the native PPO config (n_envs, n_steps, batch_size, n_epochs, torch_threads)
SWEEP = (
    (64, 128, 2048, 4, 1),
    (128, 64, 2048, 4, 1),
    (256, 64, 4096, 4, 1),
    (256, 64, 4096, 10, 1),
    (256, 64, 4096, 2, 1),
    (128, 64, 2048, 4, 2),
    (256, 32, 2048, 4, 2),
    (256, 64, 4096, 4, 2),
    (512, 64, 8192, 4, 2),
    (256, 64, 4096, 10, 2),
)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=100_000, help="timed env steps per case")
    p.add_argument("--warmup", type=int, default=20_000, help="env steps before the timing (compiles, caches)")
    p.add_argument("--dummy-steps", type=int, default=20_000, help="timed env steps of the (slow) dummy cases")
    p.add_argument("--max-steps", type=int, default=300, help="episode limit (max_steps) of the UAV envs")
    p.add_argument("--out", type=Path, default=Path("docs/results/training.md"), help="Markdown table written here")
    p.add_argument("--sweep", action="store_true", help="instead: native PPO + bestcost-field over the SWEEP layouts")
    p.add_argument("--wind", action="store_true", help="instead: the native cases in wind (WIND), beside still air")
    p.add_argument(
        "--isaa-field", action="store_true", help="instead: MaskablePPO with isaa-field against bestcost-field"
    )
    p.add_argument("--rounds", type=int, default=1, help="rounds of the reference and every case (a shared machine)")
    args = p.parse_args(argv)

    rows = []
    cases = [(None, *c, False) for c in CASES]
    if args.wind:
        cases = [(None, *c) for c in WIND_CASES]
    if args.isaa_field:  # the pool of the shipped isaa-field recipe (docs/results/mppo-isaa-sensor.md): 40 MB a world
        cases = [({"pool_size": 64, "pool_refresh": 4}, *c) for c in ISAA_FIELD_CASES]
    if args.sweep:
        cases = [
            (
                dict(zip(("n_envs", "n_steps", "batch_size", "n_epochs", "torch_threads"), s, strict=True)),
                "ppo",
                "UAVTerrain-v0",
                "native",
                "bestcost-field",
                False,
            )
            for s in SWEEP
        ]
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):  # each round: the reference, then every case against it (a shared machine)
            tag = f" [round {r + 1}]" if args.rounds > 1 else ""
            # the reference: CartPole on 1 and on 2 torch threads (the update's count in the UAV configs); the faster
            carts = {n: cartpole_throughput(args.steps, args.warmup, threads=n) for n in (1, 2)}
            cart = max(carts.values())
            for n, v in carts.items():
                label = f"CartPole-v1 (SB3 PPO, 8 DummyVecEnv, {n} torch thread{'s' * (n > 1)}){tag}"
                rows.append((label, "-", "-", f"{v:,.0f}", f"{v / cart:.2f}"))
            for layout, algo, env_id, vec, shaping, windy in tqdm(cases, desc="cases"):
                hyper = OLD if vec == "dummy" else (layout or {})
                cfg = TrainConfig(
                    algo=algo,
                    env_id=env_id,
                    timesteps=10**9,
                    eval_freq=0,
                    checkpoint_freq=10**9,
                    env_kwargs={"max_steps": args.max_steps, **(WIND if windy else {})},
                    shaping=shaping,
                    hyperparams=hyper,
                    vec=vec,
                )
                steps = args.dummy_steps if vec == "dummy" else args.steps
                res = training_throughput(cfg, steps, min(args.warmup, steps), tmp)
                label = f"uav-train {algo} {env_id}" + (f" {layout}" if layout else "") + tag
                air = "wind" if windy else "still"
                rate = f"{res.steps_per_s:,.0f}"
                rows.append((label, vec, shaping or "none", air, rate, f"{res.steps_per_s / cart:.2f}"))
    rows = [r if len(r) == 6 else (*r[:3], "-", *r[3:]) for r in rows]
    head = ("run", "--vec", "shaping", "air", "env-steps/s", "x CartPole")
    widths = [max(len(str(r[c])) for r in [*rows, head]) for c in range(len(head))]
    lines = [
        "| " + " | ".join(h.ljust(w) for h, w in zip(head, widths, strict=True)) + " |",
        "|" + "|".join("-" * (w + 2) for w in widths) + "|",
    ]
    lines += ["| " + " | ".join(str(v).ljust(w) for v, w in zip(r, widths, strict=True)) + " |" for r in rows]
    print("\n".join(lines))
    cmd = "python scripts/bench_train.py " + " ".join(sys.argv[1:] if argv is None else argv)
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    machine = f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}"
    text = (
        f"# Training throughput\n\nMeasured by `{cmd.strip()}` on {when} ({machine}); steady state, the update on "
        "the config's torch_threads, the rollout on one thread, evaluation off, random jacksboro scenarios (the "
        "native layout draws them from a cached pool).\n\n" + "\n".join(lines) + "\n"
    )
    if args.wind:
        text += f"\nIn wind (air = wind): the env options `{WIND}` over the pool's scenarios.\n"
    suffix = "_sweep" if args.sweep else "_wind" if args.wind else "_isaa_field" if args.isaa_field else ""
    out = args.out.with_name(args.out.stem + suffix + ".md") if suffix else args.out
    with atomic_path(out) as tmp_out:
        tmp_out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
