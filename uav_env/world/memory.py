"""The memory model: the bytes of a large allocation are estimated before it is made, and a request above the
budget is refused with a ``ValueError`` that names the shape, the bytes and what to change, instead of an
out-of-memory kill minutes later.

The budget is, in order: the ``max_memory_gb`` argument of the call (planner parameter, grid or cost-to-go
option), the environment variable ``UAV_MEMORY_BUDGET_GB``, or 2 GB. GB here are 10**9 bytes.

Who asks: the planning grid (:meth:`uav_env.world.grid.PlanningGrid.from_scenario`, ``GRID_BYTES_PER_VOXEL``),
the search work arrays of A* / ISAA (``planners.search.astar``), the cost-to-go table
(``planners.search.cost_to_go``), the connectivity check, and any caller that can state its arrays
(:func:`check_allocation`, e.g. the vector env's buffers).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

ENV_VAR = "UAV_MEMORY_BUDGET_GB"
DEFAULT_BUDGET_GB = 2.0
GB = 1e9

GRID_BYTES_PER_VOXEL = 32
"""Peak bytes per voxel while a PlanningGrid is built: the kept ``free``, ``layer_ok`` (1 byte each) and
``threat`` (8), and the temporaries of the feasibility codes and the threat field (tracemalloc on the jacksboro
preset: 18.2 bytes per voxel at the peak; 32 leaves room for more weather cells and obstacles)."""

SEARCH_BYTES_PER_STATE = 17
"""Work arrays of A* / ISAA per search state: g (float64), parent (int64), seen (int8). Exact ISAA has 8 states
per voxel (136 bytes per voxel), A* and voxel-closing ISAA one (plus a heading byte). The open list is not
counted: it holds the frontier, not the grid."""


class MemoryBudgetError(ValueError):
    """A large allocation refused before it was made: its message names what, the shape, the bytes, the budget and
    what to change. A ``ValueError``, so callers that handle bad input handle it too."""


def memory_budget_bytes(max_memory_gb: float | None = None) -> int:
    """The budget in bytes: ``max_memory_gb`` when given, else ``$UAV_MEMORY_BUDGET_GB``, else 2 GB."""
    if max_memory_gb is not None:
        return int(_check_gb(max_memory_gb, "max_memory_gb") * GB)
    env = os.environ.get(ENV_VAR)
    if env is None or env.strip() == "":
        return int(DEFAULT_BUDGET_GB * GB)
    try:
        value = float(env)
    except ValueError:
        raise ValueError(f"environment variable {ENV_VAR}={env!r} must be a positive number of GB") from None
    return int(_check_gb(value, ENV_VAR) * GB)


def _check_gb(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name}={value!r} must be a positive finite number of GB")
    return float(value)


def array_bytes(shape: Sequence[int], dtype: np.typing.DTypeLike | int) -> int:
    """Bytes of an array of ``shape`` and ``dtype`` (or ``dtype`` = bytes per element, for several arrays of
    one shape together)."""
    per = int(dtype) if isinstance(dtype, int) and not isinstance(dtype, bool) else np.dtype(dtype).itemsize
    return math.prod(int(s) for s in shape) * per


def format_bytes(n: float) -> str:
    """``n`` bytes as '1.23 GB' / '456.7 MB' / '12.3 kB'."""
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.2f} {unit}" if unit == "GB" else f"{n / size:.1f} {unit}"
    return f"{int(n)} B"


def check_allocation(
    what: str,
    shape: Sequence[int],
    dtype: np.typing.DTypeLike | int,
    hint: str,
    *,
    max_memory_gb: float | None = None,
) -> int:
    """Estimate the bytes of ``what`` (an array, or several: ``dtype`` may be the bytes per element of them all)
    and return them; raise :class:`MemoryBudgetError` (a ``ValueError``) naming ``what``, the shape, the bytes,
    the budget and ``hint`` (what to change: ``cell_m``, the window, ``num_envs``, ...) when they exceed
    :func:`memory_budget_bytes`."""
    need = array_bytes(shape, dtype)
    budget = memory_budget_bytes(max_memory_gb)
    if need > budget:
        dims = " x ".join(str(int(s)) for s in shape)
        raise MemoryBudgetError(
            f"{what}: {dims} ({format_bytes(need)}) exceeds the memory budget of {format_bytes(budget)} "
            f"(max_memory_gb or ${ENV_VAR}); {hint}"
        )
    return need
