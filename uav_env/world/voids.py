"""Void filling for DEM grids: harmonic (Laplace) interpolation from the valid neighbours.

Each void sample takes the mean of its 4 neighbours, solved jointly for all voids as one sparse linear system
(scipy.sparse.linalg.spsolve). The result is the smoothest surface that meets the valid samples around each
void, with no overshoot: filled values stay within the range of the valid samples that bound the void.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import spsolve


def fill_voids(heights: np.ndarray, void: np.ndarray) -> np.ndarray:
    """Return a copy of the 2D ``heights`` with the samples where ``void`` is True interpolated.

    Raises ValueError when every sample is a void.
    """
    h = np.array(heights, dtype=float)
    void = np.asarray(void, dtype=bool)
    if void.shape != h.shape:
        raise ValueError(f"void mask shape {void.shape} differs from heights shape {h.shape}")
    n_void = int(void.sum())
    if n_void == 0:
        return h
    if n_void == h.size:
        raise ValueError("every sample is a void; nothing to interpolate from")
    nx, ny = h.shape
    index = np.full(h.shape, -1, dtype=np.int64)
    vi, vj = np.nonzero(void)
    index[vi, vj] = np.arange(n_void)
    rows, cols, vals = [], [], []
    rhs = np.zeros(n_void)
    degree = np.zeros(n_void)
    for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        ni, nj = vi + di, vj + dj
        inside = (ni >= 0) & (ni < nx) & (nj >= 0) & (nj < ny)
        k = np.nonzero(inside)[0]
        ni, nj = ni[k], nj[k]
        degree[k] += 1.0
        neighbour_void = void[ni, nj]
        kv = k[neighbour_void]
        rows.append(kv)
        cols.append(index[ni[neighbour_void], nj[neighbour_void]])
        vals.append(np.full(kv.size, -1.0))
        kk = k[~neighbour_void]
        np.add.at(rhs, kk, h[ni[~neighbour_void], nj[~neighbour_void]])
    rows.append(np.arange(n_void))
    cols.append(np.arange(n_void))
    vals.append(degree)
    a = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n_void, n_void))
    # A void region that touches no valid sample would make the system singular; it cannot happen unless all
    # samples are voids (the grid is connected), which was rejected above.
    h[vi, vj] = spsolve(a.tocsc(), rhs)
    return h
