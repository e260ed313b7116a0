"""Benchmark the Gymnasium envs against CartPole-v1 in the same run.

Rows: steps/s of ``gym.make(id, scenario=...)`` for CartPole-v1, UAVTerrain-v0 and UAVTerrainDiscrete-v0
(``gymnasium.utils.performance.benchmark_step``: random actions, resets included); env-steps/s of the native vector
envs at each ``--envs`` count (``benchmark_vector_step``); the median time of a reset that draws a new random
scenario; and, per env, of a vector-env reset from a pool of ``--pool-size`` scenarios (with the first reset after
8 of them are replaced). Each steps/s case is the best of ``--rounds`` runs (the CartPole runs interleaved with the
others), so that a busy shared machine disturbs the ratio less; ``--cpu-time`` times the single envs in this
process's CPU time instead (the cores other people take away are not counted). The windy cases (``--wind``) also
show their step time over the still-air step of the same id. Targets (issue 6): single env >= 0.25 x CartPole,
vector env at 1024 envs >= 1,000,000 env-steps/s, random reset < 50 ms; (issue 16) reset from a pool < 20 us per
env; (issue 26) a step in wind, shear and moderate turbulence at most 1.15 x the still-air step. Example:

    python scripts/bench_env.py --duration 3 --rounds 3 --envs 1 64 256 1024
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np
from gymnasium.utils.performance import benchmark_step, benchmark_vector_step

import uav_env  # noqa: F401  (registers the ids)

IDS = ("UAVTerrain-v0", "UAVTerrainDiscrete-v0")


def cpu_steps_per_s(env: gym.Env, duration: float, seed: int) -> float:
    """Steps/s of ``env`` with random actions, resets included (as ``benchmark_step``), in this process's CPU time
    (``time.process_time``), for at least ``duration`` CPU seconds."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    steps, t0, spent = 0, time.process_time(), 0.0
    while spent < duration:
        for _ in range(100):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                env.reset()
        steps += 100
        spent = time.process_time() - t0
    return steps / spent


def reset_times(env_id: str, n: int, seed: int) -> float:
    """Median seconds of ``n`` resets of ``env_id`` that each draw a new random scenario (after a warm-up)."""
    env = gym.make(env_id, scenario="random")
    env.reset(seed=seed)
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        env.reset()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def pool_reset_times(env_id: str, pool_size: int, n_envs: int, rounds: int, seed: int) -> tuple[float, float]:
    """Seconds per env of a reset that draws from a pool of ``pool_size`` random scenarios (all ``n_envs`` envs
    reset at once, median of ``rounds``), and the median seconds of the first reset after a refresh of 8 slots
    (the world table taking the new worlds in)."""
    from uav_env.envs.env import EnvConfig, draw_scenario
    from uav_env.envs.pool import WorldPool
    from uav_env.envs.world_table import world_of

    discrete = env_id == "UAVTerrainDiscrete-v0"
    rng = np.random.default_rng(seed)

    def worlds(n: int) -> list:
        return [world_of(draw_scenario(EnvConfig(), None, rng), discrete) for _ in range(n)]

    pool = WorldPool(worlds(pool_size), discrete)
    venv = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", pool=pool)
    venv.reset(seed=seed)
    per_env, refresh = [], []
    for r in range(rounds):
        t0 = time.perf_counter()
        venv.reset()
        per_env.append((time.perf_counter() - t0) / n_envs)
        new = worlds(8)
        pool.replace([(8 * r + i) % pool_size for i in range(8)], new)
        t0 = time.perf_counter()
        venv.reset()
        refresh.append(time.perf_counter() - t0)
    venv.close()
    return statistics.median(per_env), statistics.median(refresh)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=3.0, help="seconds per steps/s measurement")
    parser.add_argument("--envs", type=int, nargs="+", default=[1, 64, 256, 1024], help="vector env sizes")
    parser.add_argument("--scenario", default="jacksboro", help="fixed scenario of the step benchmarks")
    parser.add_argument(
        "--wind",
        type=float,
        default=0.0,
        help="also time the single envs in a sheared, slope-lifted wind of this speed (m/s at 10 m, from 250 deg), "
        "calm and with moderate Dryden turbulence",
    )
    parser.add_argument("--resets", type=int, default=30, help="random-scenario resets timed per id")
    parser.add_argument("--shield", type=int, default=3, help="shield_legs of the shielded single-env case")
    parser.add_argument("--pool-size", type=int, default=64, help="random scenarios of the pool-reset case")
    parser.add_argument("--threads", action="store_true", help="vector envs spread over numba threads")
    parser.add_argument(
        "--cpu-time", action="store_true", help="time the single envs in CPU time (a shared, busy machine)"
    )
    parser.add_argument("--rounds", type=int, default=3, help="repeats of each case; the best is reported")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    rows: list[tuple[str, str, str, str]] = []
    # The machine may be shared: every case runs --rounds times, interleaved with CartPole, and keeps its best.
    singles = {"CartPole-v1": gym.make("CartPole-v1")}
    singles.update({env_id: gym.make(env_id, scenario=args.scenario) for env_id in IDS})
    shielded = f"UAVTerrain-v0 shield_legs={args.shield}"  # the safety shield's cost per step, random actions
    singles[shielded] = gym.make("UAVTerrain-v0", scenario=args.scenario, shield_legs=args.shield)
    if args.wind > 0:  # the wind issue's target: a step in wind at most 1.15 x the still-air step
        from uav_env.world.presets import load_scenario
        from uav_env.world.wind import ShearWind, SlopeWind

        windy = load_scenario(args.scenario).replace(fields=(ShearWind(args.wind, 250.0), SlopeWind(args.wind, 250.0)))
        singles.update({f"{env_id} in {args.wind:g} m/s wind": gym.make(env_id, scenario=windy) for env_id in IDS})
        singles.update(
            {
                f"{env_id} in {args.wind:g} m/s wind, moderate turbulence": gym.make(
                    env_id, scenario=windy, turbulence="moderate"
                )
                for env_id in IDS
            }
        )
    timer = cpu_steps_per_s if args.cpu_time else benchmark_step
    for env_id in list(singles)[1:]:
        timer(singles[env_id], 1, args.seed)  # warm-up: numba, caches
    best = dict.fromkeys(singles, 0.0)
    for _ in range(args.rounds):
        for name, env in singles.items():
            best[name] = max(best[name], timer(env, args.duration, args.seed))
    cart = best["CartPole-v1"]
    for name, sps in best.items():
        case = name if name == "CartPole-v1" else f"{name} ({args.scenario})"
        note = f"{sps / cart:.2f} x CartPole"
        still = name.split(" in ")[0]
        if still != name:  # a windy case: its step over the still-air step of its id
            note += f", step {best[still] / sps:.3f} x still air"
        rows.append(("single env", case, f"{sps:,.0f} steps/s" + (" (CPU)" if args.cpu_time else ""), note))
    for env_id in IDS:
        for n in args.envs:
            venv = gym.make_vec(
                env_id, num_envs=n, vectorization_mode="vector_entry_point", scenario=args.scenario,
                threads=args.threads,
            )  # fmt: skip
            sps = max(
                benchmark_vector_step(venv, target_duration=args.duration, seed=args.seed) for _ in range(args.rounds)
            )
            rows.append(("vector env", f"{env_id} x {n}", f"{sps:,.0f} env-steps/s", f"{sps / cart:.2f} x CartPole"))
            venv.close()
    for env_id in IDS:
        t = reset_times(env_id, args.resets, args.seed)
        rows.append(("random reset", env_id, f"{1e3 * t:.1f} ms", "median"))
    for env_id in IDS:
        per_env, refresh = pool_reset_times(env_id, args.pool_size, 1024, args.resets, args.seed)
        rows.append(("pool reset", f"{env_id} x 1024", f"{1e6 * per_env:.1f} us per env", "median, all envs at once"))
        rows.append(("pool refresh", f"{env_id}, 8 of {args.pool_size}", f"{1e3 * refresh:.1f} ms", "next reset"))

    head = ("what", "case", "speed", "note")
    widths = [max(len(r[c]) for r in [*rows, head]) for c in range(4)]
    print("| " + " | ".join(h.ljust(w) for h, w in zip(head, widths, strict=True)) + " |")
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in rows:
        print("| " + " | ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
