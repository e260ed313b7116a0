"""EACO's transition rule pieces (paper 001, eqs. 1-8), each a small vectorised function.

- eq. 2, the schedules alpha(R), beta(R) of the pheromone and heuristic exponents;
- eqs. 3-8, the heuristic eta = S * (1/D) * (1/Q) * x with the angle factor x = omega / (theta + mean theta_i)
  and the dynamic angle coefficient omega = omega0 + (1 - omega0) * g / f.

Units: distances in metres, angles in radians. Every function broadcasts over numpy arrays.
"""

from __future__ import annotations

import numpy as np

SCHEDULES = ("described", "literal", "constant")


def alpha_schedule(
    r: np.ndarray | float, r_max: float, a: float, theta: float, schedule: str = "described"
) -> np.ndarray:
    """alpha(R), the pheromone exponent at iteration R (1..R_max), eq. 2.

    The paper's text says alpha rises and beta falls over the iterations, but its printed formula
    a / (1 + theta * exp(R / R_max)) makes both fall. ``"described"`` (the default) follows the text:
    alpha = a / (1 + theta * exp(-R / R_max)) rises from a / (1 + theta) towards a / (1 + theta / e), while beta
    keeps the printed form b / (1 + theta * exp(R / R_max)) and falls; ``"literal"`` uses the printed formula for
    both. (``"constant"`` is TACO's: the caller passes the constant itself.)
    """
    r = np.asarray(r, dtype=float)
    if schedule == "described":
        return a / (1.0 + theta * np.exp(-r / r_max))
    if schedule == "literal":
        return a / (1.0 + theta * np.exp(r / r_max))
    raise ValueError(f"schedule={schedule!r} has no alpha(R); use one of {list(SCHEDULES[:2])}")


def beta_schedule(
    r: np.ndarray | float, r_max: float, b: float, theta: float, schedule: str = "described"
) -> np.ndarray:
    """beta(R) = b / (1 + theta * exp(R / R_max)), the heuristic exponent at iteration R (eq. 2; falls with R in
    both the described and the literal reading, see :func:`alpha_schedule`)."""
    if schedule not in SCHEDULES[:2]:
        raise ValueError(f"schedule={schedule!r} has no beta(R); use one of {list(SCHEDULES[:2])}")
    return b / (1.0 + theta * np.exp(np.asarray(r, dtype=float) / r_max))


def step_distance(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """D (eq. 4): Euclidean length (m) of the move p -> q, points (..., 3)."""
    return np.linalg.norm(np.asarray(q, dtype=float) - np.asarray(p, dtype=float), axis=-1)


def target_distance(q: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Q (eq. 5): Euclidean distance (m) from the candidate q (..., 3) to the goal (3,)."""
    return step_distance(q, goal)


def spatial_angle(p: np.ndarray, q: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """theta (eq. 7): the angle (rad, in [0, pi]) between the move p -> q and the direction q -> goal.

    The printed eq. 7 takes the angle at q between q->p and q->goal, which is pi for a move straight at the goal;
    the text says "a smaller angle indicates better alignment", so we measure the move vector p->q against
    q->goal (0 = heading straight at the goal). Zero-length vectors give 0."""
    p, q, goal = (np.asarray(a, dtype=float) for a in (p, q, goal))
    u, w = q - p, goal - q
    return vector_angle(u, w, np.linalg.norm(u, axis=-1), np.linalg.norm(w, axis=-1))


def vector_angle(u: np.ndarray, w: np.ndarray, nu: np.ndarray, nw: np.ndarray) -> np.ndarray:
    """The angle (rad, in [0, pi]) between the vectors u and w (..., 3) of norms nu and nw (...,); 0 where either
    is zero (the arithmetic of :func:`spatial_angle`, for callers that have the norms already)."""
    den = nu * nw
    cos = np.divide(np.sum(u * w, axis=-1), den, out=np.ones_like(den), where=den > 0)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def angle_coefficient(g: np.ndarray | int, f: int, omega0: float) -> np.ndarray:
    """omega (eq. 8) = omega0 + (1 - omega0) * g / f for the layer g (1..f) being entered. (The same for every
    candidate of a step, so it cancels in the normalisation of eq. 1.)"""
    return omega0 + (1.0 - omega0) * np.asarray(g, dtype=float) / f


def angle_factor(theta: np.ndarray, theta_mean: np.ndarray, omega: np.ndarray, eps: float = 1e-9) -> np.ndarray:
    """x (eq. 6) = omega / (theta + mean theta_i); ``theta_mean`` is the mean spatial angle over the current
    node's feasible successors (the paper's set W(i)); ``eps`` keeps the ratio finite when both are zero."""
    return np.asarray(omega, dtype=float) / (np.asarray(theta, dtype=float) + np.asarray(theta_mean) + eps)


def heuristic(feasible: np.ndarray, d: np.ndarray, q: np.ndarray, x: np.ndarray) -> np.ndarray:
    """eta (eq. 3) = S * (1/D) * (1/Q) * x, with S = 1 where ``feasible`` else 0; D, Q > 0 in metres."""
    return np.where(feasible, np.asarray(x, dtype=float) / (np.asarray(d, dtype=float) * np.asarray(q)), 0.0)


def transition_probabilities(tau: np.ndarray, eta: np.ndarray, alpha: float, beta: float) -> np.ndarray:
    """P (eq. 1) = tau^alpha * eta^beta normalised over the allowed candidates (eta > 0); (n,) -> (n,).
    All zeros when nothing is allowed. Computed in log space (no overflow for large beta)."""
    tau, eta = np.asarray(tau, dtype=float), np.asarray(eta, dtype=float)
    allowed = eta > 0
    if not allowed.any():
        return np.zeros_like(eta)
    lw = np.full(eta.shape, -np.inf)
    lw[allowed] = alpha * np.log(tau[allowed]) + beta * np.log(eta[allowed])
    w = np.exp(lw - lw.max())
    return w / w.sum()
