"""Training data for the G-FCNN: bundles on fluid-paper variants and random Jacksboro windows, graded by the
labeller of ``planners.fluid.labels`` (this module imports the planner; the labels module does not).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from planners.fluid.labels import label_bundle
from planners.fluid.planner import FluidParams, compute_bundle
from uav_env.world.obstacles import Sphere
from uav_env.world.presets import load_scenario
from uav_env.world.scenario import Scenario


def fluid_paper_variant(rng: np.random.Generator) -> Scenario:
    """The fluid-paper scenario with its spheres moved (sigma 100 m horizontally, 30 m vertically) and
    resized (x 0.8 ... 1.2); spheres that would hold the start or the goal are dropped."""
    base = load_scenario("fluid-paper")
    spheres = []
    for s in base.spheres:
        c = np.array(s.center) + rng.normal(0.0, (100.0, 100.0, 30.0))
        r = s.radius * rng.uniform(0.8, 1.2)
        if min(np.linalg.norm(c - base.start), np.linalg.norm(c - base.goal)) > r + 300.0:
            spheres.append(Sphere(tuple(c), r))
    return base.replace(spheres=tuple(spheres), name="fluid-paper variant")


def bundle_samples(
    scenario: Scenario, rng: np.random.Generator, n_streamlines: int = 34
) -> tuple[np.ndarray, np.ndarray]:
    """((k, 4) normalised objectives, (k,) labeller grades by f1, the energy spent, and f2) of the feasible
    streamlines of one bundle."""
    params = FluidParams(n_streamlines=n_streamlines, evaluator="labeller")
    _, bundle = compute_bundle(scenario, params, rng)
    ok = bundle.feasible
    if ok.sum() < 2:
        return np.zeros((0, 4)), np.zeros(0, dtype=np.int64)
    f = bundle.normalised()[ok]
    return f, label_bundle(bundle.raw[ok, 0], f[:, 1])


def generate_training_data(
    rng: np.random.Generator,
    n_bundles: int,
    n_streamlines: int = 34,
    progress: Callable[[int], None] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Samples from ``n_bundles`` bundles, alternately on fluid-paper variants and on random Jacksboro windows
    (``uav_env.world.generator.generate_scenario``). Returns ((N, 4) objectives, (N,) grades, (N,) bundle index)."""
    from uav_env.world.generator import generate_scenario
    from uav_env.world.limits import UAVLimits

    xs, ys, gs = [], [], []
    for b in range(n_bundles):
        if b % 2 == 0:
            scen = fluid_paper_variant(rng)
        else:
            lim = UAVLimits(step_m=100.0, max_turn_deg=45.0, max_climb_deg=20.0, max_dive_deg=20.0, ceiling_m=5000.0)
            scen = generate_scenario(rng, size_m=(8000.0, 8000.0), n_weather=int(rng.integers(1, 4)), limits=lim)
            scen = replace(scen, limits=replace(lim, ceiling_m=float(np.ceil(scen.terrain.max_height + 400.0))))
        f, g = bundle_samples(scen, rng, n_streamlines)
        xs.append(f)
        ys.append(g)
        gs.append(np.full(len(g), b))
        if progress is not None:
            progress(b)
    return np.vstack(xs), np.concatenate(ys), np.concatenate(gs)
