"""The env's observation type: it owns both its space and its observe function (as HighwayEnv's observation types).

One flat float32 vector of ``9 + 2 * k * k`` slots (k = ``patch_size``, default 11):

=====================  ======================================================================  ==============
slot                   meaning                                                                 range
=====================  ======================================================================  ==============
0                      altitude above the terrain under the UAV, / ``alt_scale_m``              [-10, 10]
1                      altitude AMSL / ceiling                                                  [-10, 10]
2, 3                   sin, cos of the heading psi (counter-clockwise from east)                [-1, 1]
4                      flight-path angle gamma of the last leg / (pi / 2)                       [-1, 1]
5                      3D distance to the goal / ``dist_scale_m``                               [0, 10]
6, 7                   sin, cos of the goal's bearing relative to the heading (left positive)   [-1, 1]
8                      elevation angle of the goal seen from the UAV / (pi / 2)                 [-1, 1]
9 .. 9+k*k-1           terrain patch: (terrain height - UAV altitude) / ``alt_scale_m``;        [-10, 10]
                       10 (a wall) where the sample lies outside the area
9+k*k .. 9+2*k*k-1     threat patch: weather threat W at the UAV's altitude and the current      [0, 1]
                       time; 0 outside the area
=====================  ======================================================================  ==============

The patches are egocentric and rotate with the heading: patch entry (r, c), flattened row-major, samples the
point ``(r - k//2) * step_m`` ahead and ``(c - k//2) * step_m`` to the left of the UAV (spacing = one leg).
Scaled slots are clipped to their range.

Options that append slots (off by default, so the default observation is the one above):

=====================  ======================================================================  ==============
``coarse_size`` = c    a coarse terrain patch (a minimap) like the fine one, c x c samples      [-10, 10]
                       ``coarse_stride`` legs apart, after the threat patch
``last_action``        the last action: the continuous one (heading change, flight-path          [-1, 1]
                       angle), or the lattice move's turn and climb in {-1, 0, 1}; 0 at start
``field_sensor``       the planner as a sensor: the slope of the world's potential (e.g. the     [-2, 2]
                       best-cost field, in legs) one leg ahead minus one behind, and left
                       minus right, halved; 0 in a world without one
``move_sensor``        (discrete env, with ``field_sensor``) the potential's change over each    [-2, 2]
                       of the 9 ISAA moves from the UAV's lattice state, in legs (move m's
                       landing state minus the current one); -2 for a move off the grid
=====================  ======================================================================  ==============
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from uav_env.envs import _env_kernels as K
from uav_env.envs import _step_kernels as S
from uav_env.envs.world_table import State, WorldTable


@dataclass(frozen=True)
class EgocentricObservation:
    """Own state, goal in the body frame, and k x k terrain and threat patches (see the module docstring).

    Attributes:
        patch_size: k, odd, >= 1.
        alt_scale_m: metres per unit of the altitude and terrain slots.
        dist_scale_m: metres per unit of the goal distance slot.
        coarse_size: c, 0 (no coarse patch) or odd >= 3.
        coarse_stride: legs between the coarse patch's samples (> 0).
        last_action: append the last action's two slots.
        field_sensor: append the potential's two slope slots.
        move_sensor: append the potential's change over each of the 9 lattice moves (discrete env).
    """

    patch_size: int = 11
    alt_scale_m: float = 1000.0
    dist_scale_m: float = 10_000.0
    coarse_size: int = 0
    coarse_stride: float = 4.0
    last_action: bool = False
    field_sensor: bool = False
    move_sensor: bool = False

    def __post_init__(self) -> None:
        k = self.patch_size
        if not isinstance(k, int | np.integer) or isinstance(k, bool) or k < 1 or k % 2 == 0:
            raise ValueError(f"patch_size={k!r} must be an odd integer >= 1")
        c = self.coarse_size
        if not isinstance(c, int | np.integer) or isinstance(c, bool) or not (c == 0 or (c >= 3 and c % 2 == 1)):
            raise ValueError(f"coarse_size={c!r} must be 0 (none) or an odd integer >= 3")
        s = self.coarse_stride
        if not (isinstance(s, int | float) and not isinstance(s, bool) and np.isfinite(s) and s > 0):
            raise ValueError(f"coarse_stride={s!r} must be a positive number of legs")
        for name in ("last_action", "field_sensor", "move_sensor"):
            if not isinstance(getattr(self, name), bool | np.bool_):
                raise ValueError(f"{name}={getattr(self, name)!r} must be True or False")
        for name in ("alt_scale_m", "dist_scale_m"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and np.isfinite(v) and v > 0):
                raise ValueError(f"{name}={v!r} must be a positive finite length in metres")

    @property
    def size(self) -> int:
        """Number of slots."""
        extra = (2 if self.last_action else 0) + (2 if self.field_sensor else 0) + (9 if self.move_sensor else 0)
        return K.N_OWN + 2 * self.patch_size**2 + self.coarse_size**2 + extra

    def space(self) -> spaces.Box:
        """The flat float32 Box, bounds slot by slot."""
        kk, cc = self.patch_size**2, self.coarse_size**2
        na = 2 if self.last_action else 0
        ns = (2 if self.field_sensor else 0) + (9 if self.move_sensor else 0)
        low = np.concatenate(
            [
                [-10, -10, -1, -1, -1, 0, -1, -1, -1],
                np.full(kk, -10.0),
                np.zeros(kk),
                np.full(cc, -10.0),
                -np.ones(na),
                np.full(ns, -2.0),
            ]
        )
        high = np.concatenate(
            [
                [10, 10, 1, 1, 1, 10, 1, 1, 1],
                np.full(kk, 10.0),
                np.ones(kk),
                np.full(cc, 10.0),
                np.ones(na),
                np.full(ns, 2.0),
            ]
        )
        return spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)

    def cfg(
        self, goal_bonus: float, crash_penalty: float, shaping_gamma: float = 1.0, shape: bool = False
    ) -> np.ndarray:
        """The kernels' cfg vector (reward terms, whether and with which discount worlds with a potential shape the
        reward, and the observation's options)."""
        out = np.zeros(K.N_CFG)
        out[K.C_BONUS], out[K.C_PENALTY], out[K.C_GAMMA] = goal_bonus, crash_penalty, shaping_gamma
        out[K.C_ALT], out[K.C_DIST], out[K.C_K] = self.alt_scale_m, self.dist_scale_m, self.patch_size
        out[K.C_CK], out[K.C_CSTRIDE], out[K.C_LAST] = self.coarse_size, self.coarse_stride, float(self.last_action)
        out[K.C_SHAPE], out[K.C_SENSOR] = float(shape), float(self.field_sensor)
        out[K.C_MOVES] = float(self.move_sensor)
        return out

    def observe(
        self,
        table: WorldTable,
        cfg: np.ndarray,
        state: State,
        active: np.ndarray,
        out: np.ndarray,
        parallel: bool = False,
    ) -> None:
        """Write the observations of the ``active`` envs (bool (n,)) into ``out`` (n, size) float32, in place;
        ``parallel`` spreads the envs over threads."""
        (S.observe_par if parallel else S.observe)(table.tables, cfg, state, active, out)
