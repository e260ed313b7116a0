"""EACO's pheromone updates (paper 001, eqs. 9-13) on node pheromone (one tau per layer node).

- eq. 9, local update after each move: tau <- (1 - varsigma) tau + varsigma tau0;
- eqs. 10-12, global update after each iteration: tau <- (1 - rho) tau + rho * delta_tau, with
  delta_tau = sum over the ants that used the node of C / L_k (L_k metres; ants that failed deposit nothing);
- eq. 13, the normally distributed volatilisation rho = psi / (sqrt(2 pi) sigma) exp(-(x - mu)^2 / (2 sigma^2)).
  The paper leaves x undefined ("a normalised measure of the node's position relative to the best path"); we take
  x = the node's distance to the best-so-far path in its layer plane (the best path meets each layer plane at
  exactly its own node there) divided by the layer's width (the diagonal of the layer's node box), so x is in
  [0, 1] and nodes near the best path get the largest rho (strongest reinforcement and evaporation).
"""

from __future__ import annotations

import math

import numpy as np


def local_update(tau: np.ndarray, visits: np.ndarray, varsigma: float, tau0: float) -> np.ndarray:
    """eq. 9 applied ``visits[i]`` times to node i (all ants of a layer step at once): the closed form
    tau0 + (1 - varsigma)^visits (tau - tau0) of repeated updates. (n,) -> new (n,) array."""
    return tau0 + (1.0 - varsigma) ** np.asarray(visits, dtype=float) * (np.asarray(tau, dtype=float) - tau0)


def deposits(n_nodes: int, nodes: np.ndarray, lengths: np.ndarray, c: float) -> np.ndarray:
    """delta_tau (eqs. 11-12): (n_nodes,) sum of C / L_k over the ants k at ``nodes`` (m,) with path lengths
    ``lengths`` (m,) metres; ants with a non-finite length (failed) or node < 0 deposit nothing."""
    nodes = np.asarray(nodes)
    lengths = np.asarray(lengths, dtype=float)
    ok = (nodes >= 0) & np.isfinite(lengths)
    return np.bincount(nodes[ok], weights=c / lengths[ok], minlength=n_nodes).astype(float)


def global_update(tau: np.ndarray, delta: np.ndarray, rho: np.ndarray | float) -> np.ndarray:
    """eq. 10: (1 - rho) tau + rho delta_tau; rho a scalar or per node."""
    rho = np.asarray(rho, dtype=float)
    return (1.0 - rho) * np.asarray(tau, dtype=float) + rho * np.asarray(delta, dtype=float)


def normal_volatilisation(x: np.ndarray | float, psi: float, sigma: float, mu: float) -> np.ndarray:
    """rho (eq. 13) = psi / (sqrt(2 pi) sigma) * exp(-(x - mu)^2 / (2 sigma^2))."""
    x = np.asarray(x, dtype=float)
    return psi / (math.sqrt(2.0 * math.pi) * sigma) * np.exp(-((x - mu) ** 2) / (2.0 * sigma**2))


def best_path_distance(points: np.ndarray, best_point: np.ndarray, width: float) -> np.ndarray:
    """x of eq. 13 for one layer: distance (m) of the layer's nodes ``points`` (n, 3) to the best path's node
    ``best_point`` (3,) in that layer, divided by the layer's ``width`` (m)."""
    return np.linalg.norm(np.asarray(points, dtype=float) - np.asarray(best_point, dtype=float), axis=1) / width
