"""The search's scratch memory, kept per thread between plans.

A* and ISAA need work arrays over every state of the grid (g, parent, seen flags: ``_kernel.search``), 41 MB for
a 10 km window with exact ISAA. Fresh arrays cost more than the search itself on an easy window: the operating
system zeroes every page the search touches (2 MB at a time where numpy asks for huge pages), 20-110 ms a plan
on the wind suite's windows against 2-40 ms of still-air search, and by an amount that changes from run to run. So
the arrays are kept for the next plan of the same thread: the kernel leaves them as it found them (every state
unseen), and a grid takes views of the first entries when they are large enough, else larger ones replace them.

Kept only up to ``KEEP_FRACTION`` of the memory budget (``uav_env.world.memory``): above it a plan allocates its
own and frees them with the scenario. The memory stays held until :func:`release` (or the thread ends). Plans do
not depend on it: a plan on reused arrays equals one on fresh arrays (tested).
"""

from __future__ import annotations

import threading

from uav_env.world.memory import memory_budget_bytes

KEEP_FRACTION = 0.125
"""Work arrays are kept for the next plan while their bytes are at most this share of the memory budget (250 MB
of the default 2 GB)."""

_LOCAL = threading.local()


def thread_pool() -> dict:
    """This thread's kept work arrays: a dict from the key space (per heading or not) to the arrays, the one
    ``GridSearch`` takes views of."""
    pool = getattr(_LOCAL, "pool", None)
    if pool is None:
        pool = _LOCAL.pool = {}
    return pool


def keep(nbytes: int, max_memory_gb: float | None = None) -> bool:
    """Whether work arrays of ``nbytes`` bytes may stay in the thread's pool after the plan."""
    return nbytes <= KEEP_FRACTION * memory_budget_bytes(max_memory_gb)


def release() -> None:
    """Free this thread's kept work arrays (the next plan allocates again)."""
    _LOCAL.pool = {}
