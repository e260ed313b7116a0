"""Compiled (numba) check of the shield penalty (:mod:`agents.training.shield_penalty`): whether each env's action
fails the safety shield's test (``uav_env.envs._shield_kernel._safe``: the leg is feasible and an escape of ``legs``
legs follows it), from the state the env is in now and the gust it meets now, as the shielded env's step tests it
(``_step_env``'s shield branch)."""

from __future__ import annotations

import numba as nb

from uav_env.envs._env_kernels import C_GUST, C_TURB, FS_T, IS_WORLD
from uav_env.envs._shield_kernel import _safe
from uav_env.envs._step_kernels import _episode_gust


@nb.njit(cache=True, error_model="numpy")
def unsafe_actions(tab, cfg, st, actions, legs, out):  # pragma: no cover - compiled
    """Into ``out`` (n,) bool: whether env e's action ``actions[e]`` ((n, 2), clipped to [-1, 1] as the shield clips
    it) fails the shield's test with ``legs`` legs of escape, from env e's state in ``st`` (a :class:`State` of the
    world table ``tab``, cfg the env's kernel cfg)."""
    fpar, ipar, heights, objs = tab.fpar, tab.ipar, tab.heights, tab.objs
    fst, ist, wst = st.fst, st.ist, st.wst
    weather = cfg[C_TURB] != 0.0 or cfg[C_GUST] != 0.0
    for e in range(fst.shape[0]):
        w = ist[e, IS_WORLD]
        px, py, pz, psi, t = fst[e, 0], fst[e, 1], fst[e, 2], fst[e, 3], fst[e, FS_T]
        gx = gy = gz = 0.0
        if weather:  # the gust met now, as the shielded step reads it
            gx, gy, gz = _episode_gust(fpar, ipar, heights, cfg, wst, e, w, px, py, pz, psi, t)
        a0 = min(max(actions[e, 0], -1.0), 1.0)
        a1 = min(max(actions[e, 1], -1.0), 1.0)
        out[e] = not _safe(fpar, ipar, heights, objs, w, px, py, pz, psi, t, a0, a1, legs, gx, gy, gz)
