"""The env's compiled kernels equal the world model: point and leg feasibility (Scenario.violation_codes and
first_violation), threat (threat_at) and move cost (move_cost), on many random points of a busy scenario."""

from __future__ import annotations

import numpy as np
import pytest

from uav_env import NoFlyZone, Sphere, WeatherCell, load_scenario
from uav_env.envs import _env_kernels as K
from uav_env.envs import _step_kernels as S
from uav_env.envs.world_table import State, WorldTable, world_of
from uav_env.world.metrics import move_cost
from uav_env.world.scenario import Scenario


@pytest.fixture(scope="module")
def busy() -> Scenario:
    """eaco-simple with weather (one with a top, one drifting), two spheres and two no-fly zones."""
    base = load_scenario("eaco-simple")
    weather = (
        WeatherCell((5000.0, 5000.0), 600.0, 1800.0),
        WeatherCell((2500.0, 7000.0), 400.0, 1500.0, top=900.0, velocity=(3.0, -2.0)),
    )
    spheres = (Sphere((7000.0, 3000.0, 900.0), 500.0), Sphere((3000.0, 3000.0, 700.0), 300.0))
    no_fly = (NoFlyZone((8000.0, 8000.0), 500.0, floor=200.0, top=1500.0), NoFlyZone((6500.0, 1500.0), 300.0))
    return base.replace(weather=weather, spheres=spheres, no_fly=no_fly, name="busy")


def _table(s: Scenario, discrete: bool = False) -> WorldTable:
    # Two worlds in one table, so that offsets into the shared arrays are exercised too.
    return WorldTable([world_of(load_scenario("fluid-paper"), discrete), world_of(s, discrete)])


def _points(s: Scenario, rng: np.random.Generator, n: int) -> np.ndarray:
    w, h = s.terrain.extent
    x = rng.uniform(-0.05 * w, 1.05 * w, n)
    y = rng.uniform(-0.05 * h, 1.05 * h, n)
    ground = s.terrain.height_at(x, y)
    z = ground + rng.uniform(-100.0, 600.0, n)  # many points near the terrain + clearance surface
    return np.column_stack([x, y, z])


@pytest.mark.parametrize("t", [0.0, 137.5])
def test_point_codes_equal_scenario(busy: Scenario, t: float) -> None:
    rng = np.random.default_rng(1)
    pts = _points(busy, rng, 200_000)
    fpar, ipar, heights, objs, _ = _table(busy).args()
    got = K.point_codes(fpar, ipar, heights, objs, 1, pts, t)
    want = busy.violations(pts, t)
    np.testing.assert_array_equal(got, want)
    assert set(np.unique(want)) == set(range(7)), "the sample must hit every kind of violation"


def test_leg_codes_equal_first_violation(busy: Scenario) -> None:
    rng = np.random.default_rng(2)
    n = 10_000
    p = _points(busy, rng, n)
    step = rng.normal(0.0, 1.0, (n, 3))
    q = p + rng.uniform(20.0, 300.0, (n, 1)) * step / np.linalg.norm(step, axis=1, keepdims=True)
    fpar, ipar, heights, objs, _ = _table(busy).args()
    got = K.leg_codes(fpar, ipar, heights, objs, 1, p, q, 42.0)
    want = np.array([busy.first_violation(np.vstack([a, b]), 42.0)[0] for a, b in zip(p, q, strict=True)])
    np.testing.assert_array_equal(got, want)
    assert set(np.unique(want)) == set(range(7))
    # The broad phase must have answered many legs by itself, and never a leg that the dense check rejects.
    clear = K._leg_surely_clear
    quick = np.array([clear(fpar, ipar, heights, objs, 1, *a, *b, 42.0) for a, b in zip(p, q, strict=True)])
    assert quick.sum() > n // 10 and not (quick & (want != 0)).any()


@pytest.mark.parametrize("t", [0.0, 300.0])
def test_threat_and_cost_equal_world_model(busy: Scenario, t: float) -> None:
    rng = np.random.default_rng(3)
    p = _points(busy, rng, 20_000)
    q = p + rng.normal(0.0, 80.0, p.shape)
    fpar, ipar, _, objs, _ = _table(busy).args()
    arrive = t + np.linalg.norm(q - p, axis=1) / busy.limits.speed_mps  # still air: the leg's end is met then
    th, co = K.threats_and_costs(fpar, ipar, objs, 1, p, q, t, arrive)
    np.testing.assert_allclose(th, busy.threat_at(q, t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(co, move_cost(busy, p, q, t), rtol=1e-12, atol=1e-9)
    assert (th > 0).any() and (th == 0).any()
    # the drifting cells moved while the UAV flew: q's threat at the departure time would give other costs
    _, at_departure = K.threats_and_costs(fpar, ipar, objs, 1, p, q, t, np.full(len(p), t))
    assert not np.allclose(at_departure, co, rtol=1e-9, atol=1e-6)


def _patch_points(busy: Scenario, pts: np.ndarray, psi: np.ndarray, k: int, spacing_m: float):
    """Sample points of a k x k egocentric patch: slot (r, c) is (r - k//2) spacings ahead and (c - k//2) to the
    left of each UAV; returns (px, py, inside)."""
    off = (np.arange(k) - k // 2) * spacing_m
    fwd, left = np.meshgrid(off, off, indexing="ij")
    fwd, left = fwd.ravel()[None, :], left.ravel()[None, :]
    c, s_ = np.cos(psi)[:, None], np.sin(psi)[:, None]
    px = pts[:, :1] + fwd * c - left * s_
    py = pts[:, 1:2] + fwd * s_ + left * c
    w, h = busy.terrain.extent
    return px, py, (px >= 0) & (px <= w) & (py >= 0) & (py <= h)


@pytest.mark.parametrize(
    ("k", "alt_scale", "coarse", "stride", "last"), [(11, 1000.0, 0, 4.0, False), (5, 200.0, 7, 3.0, True)]
)
def test_observation_patches_equal_world_model(
    busy: Scenario, k: int, alt_scale: float, coarse: int, stride: float, last: bool
) -> None:
    """Terrain and threat slots of S.observe (both passes, the near-cell shortcut), and the optional coarse patch,
    against Terrain.height_at and threat_at at the rotated sample points, for UAVs inside and beyond the area, at a
    drifted time; the optional last-action slots hold the state's last action."""
    from uav_env.envs.observation import EgocentricObservation

    rng = np.random.default_rng(4)
    n = 400
    pts = _points(busy, rng, n)
    pts[:, 2] = busy.terrain.height_at(pts[:, 0], pts[:, 1]) + rng.uniform(0.0, 1200.0, n)
    psi = rng.uniform(-np.pi, np.pi, n)
    steps, t = 7, 7 * busy.limits.step_m / busy.limits.speed_mps
    acts = rng.uniform(-1, 1, (n, 2))
    fst = np.column_stack([pts, psi, np.zeros(n), np.full(n, t), np.zeros(n), acts])
    ist = np.zeros((n, 6), dtype=np.int64)
    ist[:, 4], ist[:, 5] = steps, 1
    obs_type = EgocentricObservation(k, alt_scale, 10_000.0, coarse, stride, last)
    cfg = obs_type.cfg(0.0, 0.0)
    obs = np.zeros((n, obs_type.size), dtype=np.float32)
    S.observe(_table(busy).tables, cfg, State(fst, ist, np.zeros((n, K.N_WST))), np.ones(n, dtype=np.bool_), obs)
    px, py, inside = _patch_points(busy, pts, psi, k, busy.limits.step_m)
    terrain = np.clip((busy.terrain.height_at(px, py) - pts[:, 2:3]) / alt_scale, -10.0, 10.0)
    want_terrain = np.where(inside, terrain, 10.0)
    z = np.broadcast_to(pts[:, 2:3], px.shape)
    threat = busy.threat_at(np.column_stack([px.ravel(), py.ravel(), z.ravel()]), t).reshape(px.shape)
    want_threat = np.where(inside, threat, 0.0)
    kk = k * k
    end = K.N_OWN + 2 * kk
    np.testing.assert_allclose(obs[:, K.N_OWN : K.N_OWN + kk], want_terrain, rtol=0, atol=1e-5)
    np.testing.assert_allclose(obs[:, K.N_OWN + kk : end], want_threat, rtol=0, atol=1e-6)
    assert (~inside).any() and inside.any() and (want_threat > 0).any()
    if coarse:
        cx, cy, cin = _patch_points(busy, pts, psi, coarse, stride * busy.limits.step_m)
        want = np.where(cin, np.clip((busy.terrain.height_at(cx, cy) - pts[:, 2:3]) / alt_scale, -10, 10), 10.0)
        np.testing.assert_allclose(obs[:, end : end + coarse**2], want, rtol=0, atol=1e-5)
        assert (~cin).any() and cin.any()
        end += coarse**2
    if last:
        np.testing.assert_allclose(obs[:, end:], acts, rtol=0, atol=1e-6)
    assert obs.shape[1] == end + (2 if last else 0) and obs_type.space().contains(obs[0])


def test_masks_equal_grid_move_ok() -> None:
    """The discrete kernel's allowed moves are PlanningGrid.move_ok of ISAA's 9 successors."""
    from uav_env.world.grid import HEADINGS

    s = load_scenario("eaco-complex")
    world = world_of(s, discrete=True)
    grid = world.grid
    assert grid is not None
    table = WorldTable([world])
    rng = np.random.default_rng(4)
    free = np.argwhere(grid.free)
    pick = free[rng.integers(0, len(free), 3000)]
    ist = np.zeros((3000, 6), dtype=np.int64)
    ist[:, :3] = pick
    ist[:, 3] = rng.integers(0, 8, 3000)
    out = np.zeros((3000, 9), dtype=np.bool_)
    S.masks(table.tables, np.zeros(K.N_CFG), State(np.zeros((3000, K.N_FST)), ist), out)
    m = np.arange(9)
    for e in range(3000):
        h2 = (ist[e, 3] + m // 3 - 1) % 8
        b = np.column_stack([pick[e, :2] + HEADINGS[h2], pick[e, 2] + m % 3 - 1])
        np.testing.assert_array_equal(out[e], grid.move_ok(np.broadcast_to(pick[e], b.shape), b))
    assert out.any() and not out.all()


def test_masks_follow_drifting_weather() -> None:
    """With drifting cells the discrete moves equal PlanningGrid.from_scenario(s, t).move_ok (the grid of the
    current flight time fst[:, 5]), for states whose own voxel is free at that time."""
    from uav_env.world.grid import HEADINGS, PlanningGrid

    base = load_scenario("eaco-simple")
    s = base.replace(weather=(WeatherCell((3000.0, 3000.0), 700.0, 1500.0, velocity=(6.0, 4.0)),))
    world = world_of(s, discrete=True)
    rng = np.random.default_rng(5)
    for t in (0.0, 600.0):
        grid_t = PlanningGrid.from_scenario(s, t=t)
        free = np.argwhere(grid_t.free)
        pick = free[rng.integers(0, len(free), 2000)]
        ist = np.zeros((2000, 6), dtype=np.int64)
        ist[:, :3], ist[:, 3] = pick, rng.integers(0, 8, 2000)
        fst = np.zeros((2000, K.N_FST))
        fst[:, 5] = t
        out = np.zeros((2000, 9), dtype=np.bool_)
        S.masks(WorldTable([world]).tables, np.zeros(K.N_CFG), State(fst, ist), out)
        m = np.arange(9)
        for e in range(2000):
            h2 = (ist[e, 3] + m // 3 - 1) % 8
            b = np.column_stack([pick[e, :2] + HEADINGS[h2], pick[e, 2] + m % 3 - 1])
            np.testing.assert_array_equal(out[e], grid_t.move_ok(np.broadcast_to(pick[e], b.shape), b))


@pytest.mark.parametrize("psi", [np.pi / 2, np.pi, -np.pi / 2])
def test_patch_samples_on_the_edge_count_as_inside(busy: Scenario, psi: float) -> None:
    """A lattice UAV whose patch samples fall on the area's edge up to rounding (cos(pi/2) = 6e-17) sees them
    inside: the terrain and threat there, never the beyond-the-edge values (which side a sample at -1e-14 m landed
    on depended on the compiled code's arithmetic order: a cold and a cached numba compile disagreed)."""
    from uav_env.envs.observation import EgocentricObservation

    k, step = 11, busy.limits.step_m
    x = y = (k // 2) * step  # 5 legs from the corner: the patch's edge row or column lies on x = 0 or y = 0
    z = float(busy.terrain.height_at(np.array([x]), np.array([y]))[0]) + 300.0
    cell = busy.replace(weather=(WeatherCell((0.0, 0.0), 100.0, 2500.0),))
    fst = np.zeros((1, K.N_FST))
    fst[0, :4] = x, y, z, psi
    ist = np.zeros((1, 6), dtype=np.int64)
    ist[0, 5] = 1
    obs_type = EgocentricObservation(k, 1000.0, 10_000.0)
    obs = np.zeros((1, obs_type.size), dtype=np.float32)
    st = State(fst, ist, np.zeros((1, K.N_WST)))
    S.observe(_table(cell).tables, obs_type.cfg(0.0, 0.0), st, np.ones(1, dtype=np.bool_), obs)
    px, py, _ = _patch_points(cell, fst[:, :3], np.array([psi]), k, step)
    edge = (np.abs(px) < 1e-6) | (np.abs(py) < 1e-6)
    on = edge & (px > -1e-6) & (py > -1e-6)
    assert on.sum() >= k
    threat = cell.threat_at(np.column_stack([px[on], py[on], np.full(on.sum(), z)]), 0.0)
    terrain = (cell.terrain.height_at(np.clip(px[on], 0, None), np.clip(py[on], 0, None)) - z) / 1000.0
    kk = k * k
    np.testing.assert_allclose(obs[0, K.N_OWN + kk : K.N_OWN + 2 * kk][on.ravel()], threat, atol=1e-6)
    np.testing.assert_allclose(obs[0, K.N_OWN : K.N_OWN + kk][on.ravel()], terrain, atol=1e-5)
    assert (threat > 0).all()
