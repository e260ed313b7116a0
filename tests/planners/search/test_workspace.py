"""The search's work arrays kept per thread between plans (``planners.search.workspace``)."""

import threading

import numpy as np
import pytest

from planners import plan
from planners.search import _kernel, workspace
from planners.search.astar import GridSearch, grid_search
from tests.planners.search.test_astar import small_scenario


def _same(a, b) -> None:
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.cost == b.cost and a.stats["expanded"] == b.stats["expanded"]


@pytest.mark.parametrize("name", ["isaa", "astar", "dijkstra"])
def test_a_plan_on_kept_arrays_equals_one_on_fresh_arrays(name):
    scn = small_scenario(2)
    workspace.release()
    fresh = plan(name, scn.replace())
    kept = workspace.thread_pool()
    assert kept, "the plan's work arrays were not kept for the next one"
    arrays = next(iter(kept.values()))
    assert not arrays[2].any(), "a plan left states marked in the kept arrays"
    other = plan(name, small_scenario(4).replace())  # another world on the same arrays between the two
    assert other.success
    again = plan(name, scn.replace())
    assert next(iter(workspace.thread_pool().values()))[0] is arrays[0]  # reused, not allocated again
    _same(fresh, again)


def test_voxel_closing_isaa_on_kept_arrays_equals_fresh():
    scn = small_scenario(3)
    workspace.release()
    a = plan("isaa", scn.replace(), close_on="voxel")
    plan("isaa", small_scenario(5).replace(), close_on="voxel")
    _same(a, plan("isaa", scn.replace(), close_on="voxel"))


def test_arrays_above_the_kept_share_of_the_budget_are_not_kept(monkeypatch):
    workspace.release()
    monkeypatch.setattr(workspace, "KEEP_FRACTION", 1e-9)
    r = plan("isaa", small_scenario(2).replace())
    assert r.success and workspace.thread_pool() == {}


def test_each_thread_keeps_its_own_arrays():
    workspace.release()
    plan("astar", small_scenario(2).replace())
    mine = workspace.thread_pool()
    seen = {}

    def other() -> None:
        seen["pool"] = workspace.thread_pool()
        plan("astar", small_scenario(2).replace())

    t = threading.Thread(target=other)
    t.start()
    t.join()
    assert seen["pool"] is not mine and seen["pool"] and mine


def test_a_search_cut_short_leaves_its_arrays_clean(monkeypatch):
    scn = small_scenario(2).replace()
    workspace.release()
    reference = plan("isaa", scn.replace())
    other = scn.replace()
    plan("isaa", other)  # another grid holding views of the same kept arrays
    assert workspace.thread_pool()

    def interrupted(*args):
        args[19][:] = _kernel.OPEN  # states left marked, as a search stopped half-way would leave them
        raise KeyboardInterrupt

    monkeypatch.setattr(_kernel, "search", interrupted)
    gs = grid_search(scn)
    with pytest.raises(KeyboardInterrupt):
        plan("isaa", scn)
    assert isinstance(gs, GridSearch)
    for _g, _parent, seen, _head in gs._arrays.values():
        assert not seen.any()  # every view of the kept arrays sees every state unseen again
    monkeypatch.undo()
    _same(plan("isaa", other), reference)
    _same(plan("isaa", scn), reference)
