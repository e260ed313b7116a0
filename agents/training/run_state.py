"""What a checkpoint needs beyond the model for a resumed run to equal an uninterrupted one (native layout): the
vector env's state (positions, step counts, worlds, each env's generator), the adapter's episode statistics, the
scenario pool's contents and clock, SB3's last observation and episode buffers, the callback's schedule, and the
global random states SB3 draws from (NumPy's minibatch shuffles, torch's action samples, Python's random).

A checkpoint is taken at a rollout boundary, after the update, where all of these agree with each other. It is
written as a :mod:`agents.safe_store` file (NumPy ``.npz`` read with ``allow_pickle=False``), so that reading a
crafted one runs no code.
"""

from __future__ import annotations

import random
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from agents import safe_store

SB3_FIELDS = ("_last_obs", "_last_episode_starts", "_last_original_obs", "ep_info_buffer", "ep_success_buffer")


def capture(model: Any, venv: Any, pool: Any, callback: Any) -> dict[str, Any]:
    """The run's state beside ``model`` (``venv`` a :class:`agents.training.sb3_vec.NativeVecEnv`)."""
    import torch

    return {
        "env": venv.get_state(),
        "pool": pool.get_state() if pool is not None else None,
        "sb3": {k: getattr(model, k, None) for k in SB3_FIELDS},
        "callback": callback.get_state(),
        "rng": {
            "numpy": np.random.get_state(),  # noqa: NPY002 - SB3 shuffles with the global RNG
            "torch": torch.get_rng_state(),
            "python": random.getstate(),
        },
    }


@contextmanager
def global_rng_kept() -> Iterator[None]:
    """Put NumPy's, torch's and Python's global random states back as they were on leaving (loading an SB3 model
    re-seeds them with its seed; a run that reads one after restoring its state must not lose it)."""
    import torch

    kept = np.random.get_state(), torch.get_rng_state(), random.getstate()  # noqa: NPY002 - SB3 draws from it
    try:
        yield
    finally:
        np.random.set_state(kept[0])  # noqa: NPY002 - SB3 draws from it
        torch.set_rng_state(kept[1])
        random.setstate(kept[2])


def restore(state: dict[str, Any], model: Any, venv: Any, pool: Any, callback: Any) -> None:
    """Put a captured state back (the inverse of :func:`capture`)."""
    import torch

    if pool is not None and state["pool"] is not None:
        pool.set_state(state["pool"])
    venv.set_state(state["env"])
    for k, v in state["sb3"].items():
        setattr(model, k, v)
    callback.set_state(state["callback"])
    np.random.set_state(state["rng"]["numpy"])  # noqa: NPY002 - SB3 shuffles with the global RNG
    torch.set_rng_state(state["rng"]["torch"])
    random.setstate(state["rng"]["python"])


SUFFIX = ".run.npz"


def write(path: Path, state: dict[str, Any]) -> None:
    """Write a captured state to ``path`` (a safe store: no pickle), atomically."""
    safe_store.write(path, state)


def read(path: Path) -> dict[str, Any]:
    """The run state at ``path``; ValueError naming the file when it is not one (a pickle of an older version
    included: it is never unpickled)."""
    try:
        state = safe_store.read(path)
    except ValueError as exc:
        raise ValueError(f"not a run state: {exc}; resume from the checkpoint alone by deleting it") from None
    if not isinstance(state, dict) or not {"env", "pool", "sb3", "callback", "rng"} <= set(state):
        raise ValueError(f"{path}: not a run state (it lacks the run's env, pool, sb3, callback or rng state)")
    return state
