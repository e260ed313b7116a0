"""The scenario pool of training: N random scenarios drawn once from a seeded generator over one or several DEMs,
packed for the env's kernels with their shaping potentials, so that a reset picks one (microseconds) instead of
drawing a new scenario (tens of milliseconds).

Scenario k of a pool is ``generate_scenario(default_rng([seed, k]), dem=...)`` (the DEM drawn first from the same
generator when there are several), so a pool is the same on every machine. The first ``size`` scenarios and their
potentials are cached on disk under a key of the config, the DEM files' contents and the code that draws them
(an :mod:`agents.safe_store` file, NumPy ``.npz`` read without pickle, so a crafted cache file runs no code; written
atomically; a corrupt or foreign cache file, or one whose entries are not the pool's, is rebuilt with a warning),
so a second run with the same config starts in seconds. ``refresh()`` replaces
``refresh`` slots (round robin) with the next scenarios k = size, size + 1, ...: variety grows without bound while
each refresh stays deterministic. New scenarios are drawn ahead in a background process.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import hashlib
import json
import multiprocessing
import os
import threading
import time
import warnings
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents import safe_store
from agents.fingerprint import file_digest, files_fingerprint
from uav_env.envs.pool import WorldPool
from uav_env.envs.world_table import World, with_potential, world_of
from uav_env.io.dem_paths import resolve_dem
from uav_env.world.generator import GeneratorConfig, generate_scenario
from uav_env.world.memory import check_allocation
from uav_env.world.scenario import Scenario

CACHE_FORMAT = 3  # 3: a safe store (no pickle), keyed by DEM contents and code
CACHE_DIR_VAR = "UAV_POOL_CACHE"
SHAPINGS = (None, "bestcost-field", "isaa-field")


@dataclass(frozen=True)
class PoolConfig:
    """A scenario pool.

    Attributes:
        size: scenarios in the pool (>= 1).
        seed: the pool's seed (scenario k uses ``default_rng([seed, k])``).
        dem: DEM names (sample names or file names within the DEM folder, see ``uav_env.io.dem_paths``).
        generator: ``GeneratorConfig`` overrides (e.g. ``{"size_m": [8000, 8000]}``).
        shaping: the in-kernel field shaping: None, ``"bestcost-field"`` or ``"isaa-field"``.
        sensor: the field the observation's planner sensor reads (``field_sensor``): None or a field kind; with a
            shaping too it must be the same field (a world carries one potential).
        discrete: pack the worlds for ``UAVTerrainDiscrete-v0`` (with planning grids).
        refresh: slots replaced by each ``refresh()`` (0: a fixed pool).
    """

    size: int = 256
    seed: int = 0
    dem: tuple[str, ...] = ("jacksboro",)
    generator: dict[str, Any] = field(default_factory=dict)
    shaping: str | None = None
    discrete: bool = False
    refresh: int = 0
    sensor: str | None = None

    def __post_init__(self) -> None:
        for name, low in (("size", 1), ("refresh", 0)):
            v = getattr(self, name)
            if not (isinstance(v, int | np.integer) and not isinstance(v, bool) and v >= low):
                raise ValueError(f"pool {name}={v!r} must be an integer >= {low}")
        if self.refresh > self.size:
            raise ValueError(f"pool refresh={self.refresh} must be <= size={self.size}")
        if self.shaping not in SHAPINGS:
            raise ValueError(f"pool shaping={self.shaping!r} must be one of {list(SHAPINGS)}")
        if self.sensor not in SHAPINGS:
            raise ValueError(f"pool sensor={self.sensor!r} must be one of {list(SHAPINGS)}")
        if self.shaping and self.sensor and self.shaping != self.sensor:
            raise ValueError(f"pool shaping={self.shaping!r} and sensor={self.sensor!r} must be the same field")
        if isinstance(self.dem, str) or not self.dem or not all(isinstance(d, str) for d in self.dem):
            raise ValueError(f"pool dem={self.dem!r} must be a non-empty tuple of DEM names")
        for d in self.dem:
            resolve_dem(d)  # a DEM that cannot be found is an error now, naming it
        if not isinstance(self.generator, dict):
            raise ValueError(f"pool generator={self.generator!r} must be a mapping of GeneratorConfig overrides")
        unknown = sorted(set(self.generator) - {f for f in GeneratorConfig.__dataclass_fields__})
        if unknown:
            raise ValueError(
                f"pool generator: unknown option(s) {unknown}; valid: {list(GeneratorConfig.__dataclass_fields__)}"
            )
        try:
            GeneratorConfig(**self.generator)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"pool generator={dict(self.generator)!r}: {exc}") from None

    def key(self) -> str:
        """The cache key: a hash of the config (with the generator's resolved defaults), each DEM file's contents
        (a tile replaced by another of the same size is another pool), the code that draws and packs the scenarios
        (:data:`POOL_CODE`) and the cache format."""
        dems = []
        for d in self.dem:
            path = resolve_dem(d)
            dems.append([d, file_digest(path) if isinstance(path, Path) else str(path)])
        record = {
            **asdict(self),
            "generator": asdict(GeneratorConfig(**self.generator)),
            "dem": dems,
            "refresh": 0,
            "format": CACHE_FORMAT,
            "code": files_fingerprint(POOL_CODE),
        }
        return hashlib.sha256(json.dumps(record, sort_keys=True, default=str).encode()).hexdigest()[:20]


# the code a pool's scenarios and potentials come from (the world model, the DEM readers, the packing, the fields)
POOL_CODE = (
    "uav_env/world",
    "uav_env/io",
    "uav_env/envs/world_table.py",
    "agents/shaping.py",
    "agents/bestcost.py",
    "planners/search",
)


@dataclass(frozen=True, eq=False)
class PoolEntry:
    """Scenario k of a pool and its potential arrays (None without shaping, and once packed: the packed world
    carries them, and a second copy would double a pool's memory and checkpoints, 40 MB per world of the
    ``isaa-field``)."""

    k: int
    scenario: Scenario
    potential: tuple[np.ndarray, float, float] | None


def draw_scenario(cfg: PoolConfig, k: int) -> Scenario:
    """Scenario k of the pool ``cfg`` (without its potential)."""
    rng = np.random.default_rng([cfg.seed, k])
    dem = cfg.dem[0] if len(cfg.dem) == 1 else cfg.dem[int(rng.integers(len(cfg.dem)))]
    try:
        return generate_scenario(rng, dem=resolve_dem(dem), **dict(cfg.generator))
    except (RuntimeError, ValueError) as exc:
        raise ValueError(f"pool scenario {k} (generator={dict(cfg.generator)!r}): {exc}") from None


def draw_entry(cfg: PoolConfig, k: int, keep_cache: bool = False) -> PoolEntry:
    """Scenario k of the pool ``cfg`` with its potential (picklable: the background worker runs it). Its cached
    grids are dropped (rebuilt where the world is packed; the pickle stays small) unless ``keep_cache``."""
    s = draw_scenario(cfg, k)
    potential = None
    kind = cfg.shaping or cfg.sensor
    if kind is not None:
        from agents.shaping import potential_arrays

        potential = potential_arrays(s, kind)
    if not keep_cache:
        s.clear_cache()
    return PoolEntry(k, s, potential)


def draw_packed(cfg: PoolConfig, k: int) -> tuple[PoolEntry, World]:
    """:func:`draw_entry` and its packed world, built where it is drawn (the background worker), so that a refresh
    costs the main process no grid or potential work; the packing reuses the planning grid the draw and the
    potential built."""
    entry = draw_entry(cfg, k, keep_cache=True)
    world = pack(entry, cfg.discrete)
    entry.scenario.clear_cache()
    return packed_entry(entry), world


def packed_entry(entry: PoolEntry) -> PoolEntry:
    """``entry`` without its potential arrays (which its packed world holds)."""
    return entry if entry.potential is None else dataclasses.replace(entry, potential=None)


def exit_with_parent(parent: int, poll_s: float = 1.0) -> None:
    """Worker initializer: a daemon thread ends this worker once its parent process is gone. A training run killed
    with SIGKILL (the OOM killer, a preempted job) otherwise leaves its pool worker behind, blocked for good on a
    pipe that no one reads (seen after ``tests/test_resume_exact.py``)."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(poll_s)
        os._exit(0)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def default_cache_dir() -> Path:
    """``$UAV_POOL_CACHE``, else ``$XDG_CACHE_HOME/uav-terrain-gym/pools`` (``~/.cache/...``)."""
    env = os.environ.get(CACHE_DIR_VAR)
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "uav-terrain-gym" / "pools"


def usable_cache_dir() -> Path | None:
    """:func:`default_cache_dir` when it is (or can be made) a writable folder; else None with a warning naming
    ``$UAV_POOL_CACHE`` (training goes on without the cache), checked before the pool is drawn."""
    d = default_cache_dir()
    where = f"${CACHE_DIR_VAR}={str(d)!r}" if os.environ.get(CACHE_DIR_VAR) else f"the pool cache folder {str(d)!r}"
    problem = None
    if d.exists() and not d.is_dir():
        problem = "is not a folder"
    else:
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            problem = f"cannot be made ({exc.strerror or exc})"
        else:
            if not os.access(d, os.W_OK | os.X_OK):
                problem = "is not writable"
    if problem is None:
        return d
    warnings.warn(
        f"{where} {problem}: training without the pool cache (set {CACHE_DIR_VAR} to a writable folder)", stacklevel=2
    )
    return None


POOL_OVERHEAD = 1.5  # RSS per pool entry / the bytes of its arrays (measured: 1.3-1.7 over the three kinds)


def array_nbytes(x: Any, seen: set[int] | None = None) -> int:
    """The bytes of the NumPy arrays inside ``x`` (dataclasses, named tuples, lists, tuples, dicts), each once."""
    seen = set() if seen is None else seen
    if id(x) in seen:
        return 0
    seen.add(id(x))
    if isinstance(x, np.ndarray):
        return int(x.nbytes)
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return sum(array_nbytes(v, seen) for v in vars(x).values())
    if isinstance(x, list | tuple):
        return sum(array_nbytes(v, seen) for v in x)
    if isinstance(x, dict):
        return sum(array_nbytes(v, seen) for v in x.values())
    return 0


def check_pool_memory(cfg: PoolConfig, first: PoolEntry) -> None:
    """:class:`uav_env.world.memory.MemoryBudgetError` before the pool is drawn when ``cfg.size`` entries like
    ``first`` (its scenario, potential and packed world) exceed the memory budget, naming what to change."""
    per = POOL_OVERHEAD * (array_nbytes(first) + array_nbytes(pack(first, cfg.discrete)))
    check_allocation(
        f"scenario pool (pool_size={cfg.size} scenarios, their potentials and packed worlds)",
        (cfg.size,),
        max(1, int(per)),
        "lower pool_size (--hyper pool_size=N), the window (generator size_m), or use a lighter shaping",
    )


def cache_file(cfg: PoolConfig, cache_dir: str | os.PathLike[str]) -> Path:
    """The cache file of the pool ``cfg`` in ``cache_dir``."""
    return Path(cache_dir) / f"pool-{cfg.key()}.npz"


def same_scenario(a: Scenario, b: Scenario) -> bool:
    """Whether two scenarios have the same terrain heights, start, goal and summary (a cache's spot check)."""
    return (
        a.summary() == b.summary()
        and np.array_equal(a.terrain.heights, b.terrain.heights)
        and np.array_equal(a.start, b.start)
        and np.array_equal(a.goal, b.goal)
    )


def pack(entry: PoolEntry, discrete: bool) -> World:
    """The kernels' world of an entry (its potential packed in)."""
    world = world_of(entry.scenario, discrete)
    return world if entry.potential is None else with_potential(world, *entry.potential)


class ScenarioPool:
    """The pool of ``cfg``: ``world_pool`` is what the vector env draws from.

    Args:
        cfg: the pool's config.
        cache_dir: where the first ``size`` entries are cached (None: no cache).
        workers: background processes drawing new scenarios (0: draw in this process).
        progress: called as ``progress(done, total)`` while the pool is built.
    """

    def __init__(
        self,
        cfg: PoolConfig,
        cache_dir: str | os.PathLike[str] | None = None,
        workers: int = 1,
        progress: Callable[[int, int], None] | None = None,
    ) -> None:
        if not (isinstance(workers, int) and workers >= 0):
            raise ValueError(f"workers={workers!r} must be an integer >= 0")
        self.cfg = cfg
        self.cache_file = cache_file(cfg, cache_dir) if cache_dir is not None else None
        self._executor: cf.ProcessPoolExecutor | None = None
        if workers:
            ctx = multiprocessing.get_context("spawn")  # no fork of a process that holds torch's threads
            self._executor = cf.ProcessPoolExecutor(
                workers, mp_context=ctx, initializer=exit_with_parent, initargs=(os.getpid(),)
            )
        self._ahead: deque[cf.Future[tuple[PoolEntry, World]]] = deque()
        self._next_k = cfg.size
        self.loaded_from_cache = False
        entries = self._load_cache()
        if entries is None:
            first = draw_entry(cfg, 0)  # the pool's size in bytes, from its first scenario, before the others
            check_pool_memory(cfg, first)
            if progress:
                progress(1, cfg.size)
            rest = self._draw_many(range(1, cfg.size), (lambda d, n: progress(d + 1, n + 1)) if progress else None)
            entries = [first, *rest]
            self._write_cache(entries)
        self.world_pool = WorldPool([pack(e, cfg.discrete) for e in entries], cfg.discrete)
        self.entries: list[PoolEntry] = [packed_entry(e) for e in entries]
        self.refreshes = 0
        self._prefetch()

    # ------------------------------------------------------------------ cache
    def _load_cache(self) -> list[PoolEntry] | None:
        if self.cache_file is None or not self.cache_file.is_file():
            return None
        try:
            record = safe_store.read(self.cache_file)  # no pickle: a crafted file runs nothing
            if not isinstance(record, dict) or record.get("key") != self.cfg.key():
                raise ValueError("it belongs to another pool config")
            entries = record.get("entries")
            if not isinstance(entries, list) or not all(isinstance(e, PoolEntry) for e in entries):
                raise ValueError("it holds something else than pool entries")
            if [e.k for e in entries] != list(range(self.cfg.size)):
                ks = [e.k for e in entries]
                raise ValueError(f"its entries are scenarios {ks[:8]}..., not 0..{self.cfg.size - 1}")
            if not same_scenario(entries[0].scenario, draw_scenario(self.cfg, 0)):
                raise ValueError("its scenario 0 is not the pool's (drawn again to check)")
        except Exception as exc:  # a truncated, corrupt, foreign or crafted file: rebuild it
            warnings.warn(f"pool cache {self.cache_file} is unusable ({exc}); rebuilding it", stacklevel=3)
            return None
        self.loaded_from_cache = True
        return entries

    def _write_cache(self, entries: list[PoolEntry]) -> None:
        if self.cache_file is None:
            return
        try:
            safe_store.write(self.cache_file, {"key": self.cfg.key(), "config": asdict(self.cfg), "entries": entries})
        except OSError as exc:  # the cache is an optimisation: a run never fails for it
            warnings.warn(
                f"pool cache {self.cache_file} could not be written ({exc}); training without it", stacklevel=3
            )

    # ------------------------------------------------------------------ drawing
    def _draw_many(self, ks: Sequence[int] | range, progress: Callable[[int, int], None] | None) -> list[PoolEntry]:
        ks = list(ks)
        if self._executor is None:
            out = []
            for n, k in enumerate(ks):
                out.append(draw_entry(self.cfg, k))
                if progress:
                    progress(n + 1, len(ks))
            return out
        futures = [self._executor.submit(draw_entry, self.cfg, k) for k in ks]
        out = []
        for n, fut in enumerate(futures):
            try:
                out.append(fut.result())
            except ValueError as exc:  # the worker's traceback is not the user's: one line naming the cause
                for f in futures:
                    f.cancel()
                raise ValueError(str(exc)) from None
            if progress:
                progress(n + 1, len(ks))
        return out

    def _prefetch(self) -> None:
        """Keep the next two refreshes' scenarios drawing in the background."""
        if self._executor is None or self.cfg.refresh == 0:
            return
        while len(self._ahead) < 2 * self.cfg.refresh:
            self._ahead.append(self._executor.submit(draw_packed, self.cfg, self._next_k + len(self._ahead)))

    def refresh(self) -> int:
        """Replace the next ``cfg.refresh`` slots (round robin) with the next scenarios; returns how many."""
        n = self.cfg.refresh
        if n == 0:
            return 0
        new: list[tuple[PoolEntry, World]] = []
        for _ in range(n):
            new.append(self._ahead.popleft().result() if self._ahead else draw_packed(self.cfg, self._next_k))
            self._next_k += 1
        slots = [e.k % self.cfg.size for e, _ in new]
        for slot, (e, _) in zip(slots, new, strict=True):
            self.entries[slot] = e
        self.world_pool.replace(slots, [w for _, w in new])
        self.refreshes += 1
        self._prefetch()
        return n

    @property
    def scenarios(self) -> list[Scenario]:
        return [e.scenario for e in self.entries]

    def get_state(self) -> dict[str, Any]:
        """The pool's contents and clock (a checkpoint's): entries, the next scenario index, refreshes."""
        return {
            "entries": list(self.entries),
            "worlds": list(self.world_pool.worlds),
            "next_k": self._next_k,
            "refreshes": self.refreshes,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`get_state`: the same contents and packed worlds, and draws ahead from the same clock."""
        for fut in self._ahead:
            fut.cancel()
        self._ahead.clear()
        self.entries = list(state["entries"])
        self._next_k = int(state["next_k"])
        self.refreshes = int(state["refreshes"])
        self.world_pool.replace(range(self.cfg.size), state["worlds"])
        self._prefetch()

    def close(self) -> None:
        """Stop the background worker (pending draws are cancelled)."""
        if self._executor is not None:
            for fut in self._ahead:
                fut.cancel()
            self._ahead.clear()
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None

    def __enter__(self) -> ScenarioPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
