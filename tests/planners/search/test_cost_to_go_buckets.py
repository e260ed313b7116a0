"""The bucket-queue field kernel against the binary-heap one: the same values bit for bit, and its fallbacks."""

import dataclasses
import math

import numpy as np
import pytest

from agents import suite
from planners.search import _kernel as kernel
from planners.search import cost_to_go as ctg_module
from planners.search.air import OFF
from planners.search.astar import VOXEL_MOVES, grid_search
from planners.search.cost_to_go import cost_to_go
from tests.planners.search.test_astar import small_scenario


def _heap_field(scn, planner: str, max_cost: float = math.inf) -> tuple[np.ndarray, int]:
    """The field by the binary-heap kernel (the one the bucket kernel replaced), flat, and its settled count."""
    grid = grid_search(scn).grid
    isaa = planner == "isaa"
    out = np.empty(grid.free.size * (8 if isaa else 1))
    turn_steps = math.floor(scn.limits.max_turn_deg / 45.0 + 1e-9)
    goal = np.asarray(grid.nearest_free(scn.goal))
    w = np.asarray(scn.weights)
    args = (np.asarray(grid.cell), w, goal, isaa, turn_steps, VOXEL_MOVES, float(max_cost), out, *_still_air())
    settled = kernel.backward_dijkstra(grid.free, grid.layer_ok, grid.threat, *args)
    return out, int(settled)


def _still_air() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return OFF.air, OFF.hmid, OFF.wflat


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def _with_turn(scn, deg: float):
    return scn.replace(limits=dataclasses.replace(scn.limits, max_turn_deg=deg))


@pytest.mark.parametrize("planner", ["isaa", "astar"])
@pytest.mark.parametrize("weights", [(0.6, 0.2, 0.2), (0.2, 0.5, 0.3), (1.0, 0.0, 0.0)])
def test_bucket_field_is_the_heap_field_bit_for_bit(planner, weights):
    for seed in (0, 1):
        scn = small_scenario(seed, weights=weights)
        ref, settled = _heap_field(scn, planner)
        ctg = cost_to_go(scn, planner)
        assert _same_bits(ctg.values.reshape(-1), ref)
        assert ctg.settled == settled


def test_straight_only_turns_and_max_cost_give_the_heap_field():
    scn = _with_turn(small_scenario(2), 30.0)  # below 45 deg: no turn at all on the lattice
    ref, settled = _heap_field(scn, "isaa")
    assert _same_bits(cost_to_go(scn, "isaa").values.reshape(-1), ref)
    cap = 0.4 * float(ref[np.isfinite(ref)].max())
    ref, settled = _heap_field(scn, "isaa", max_cost=cap)
    part = cost_to_go(scn, "isaa", max_cost=cap)
    assert _same_bits(part.values.reshape(-1), ref) and part.settled == settled


def test_a_jacksboro_test_window_gives_the_heap_field():
    scn = suite("test", n=1)[0].scenario
    ref, settled = _heap_field(scn, "isaa")
    ctg = cost_to_go(scn, "isaa")
    assert _same_bits(ctg.values.reshape(-1), ref) and ctg.settled == settled


def test_free_moves_fall_back_to_the_heap():
    """With k1 = 0 and no threat, a level move costs nothing: no bucket width fits, the heap runs."""
    scn = small_scenario(0, weights=(0.0, 1.0, 0.0))
    grid = grid_search(scn).grid
    _, length, climb = kernel.move_tables(np.asarray(grid.cell), True, VOXEL_MOVES)
    assert ctg_module._bucket_ring(grid, np.asarray(scn.weights), length, climb) == (0.0, 0)
    ref, settled = _heap_field(scn, "isaa")
    ctg = cost_to_go(scn, "isaa")
    assert _same_bits(ctg.values.reshape(-1), ref) and ctg.settled == settled


def test_the_kernel_refuses_a_ring_that_does_not_fit_and_grows_full_buckets(monkeypatch):
    scn = small_scenario(1)
    grid = grid_search(scn).grid
    steps, length, climb = kernel.move_tables(np.asarray(grid.cell), True, VOXEL_MOVES)
    width, n_buckets = ctg_module._bucket_ring(grid, np.asarray(scn.weights), length, climb)
    goal = np.asarray(grid.nearest_free(scn.goal))
    out = np.empty(grid.free.size * 8)

    def run(width_: float, n_buckets_: int, cap: int) -> int:
        args = (np.asarray(scn.weights), goal, True, 1, steps, length, climb, math.inf, width_, n_buckets_, cap, out)
        return kernel.backward_dijkstra_buckets(grid.free, grid.layer_ok, grid.threat, *args)

    assert run(4.0 * width, n_buckets, 1 << 16) == -1  # a move cheaper than the width
    assert run(width, 2, 1 << 16) == -1  # a move dearer than the ring
    assert run(width, n_buckets, 8) == -2  # a full bucket
    ref, settled = _heap_field(scn, "isaa")
    # the caller falls back to the heap on -1 and doubles the buckets on -2: the same field either way
    monkeypatch.setattr(ctg_module, "_bucket_ring", lambda *a: (4.0 * width, n_buckets))
    assert _same_bits(cost_to_go(scn, "isaa").values.reshape(-1), ref)
    monkeypatch.setattr(ctg_module, "_bucket_ring", lambda *a: (width, n_buckets))
    monkeypatch.setattr(ctg_module, "_first_cap", lambda *a: 8)  # start from 8-state buckets
    c = cost_to_go(scn, "isaa")
    assert _same_bits(c.values.reshape(-1), ref) and c.settled == settled
