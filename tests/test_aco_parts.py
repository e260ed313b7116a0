"""The colony's formulas with hand values: schedules (eq. 2), heuristic factors (eqs. 1, 3-8), pheromone (eqs. 9-13)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planners.aco_heuristic import (
    alpha_schedule,
    angle_coefficient,
    angle_factor,
    beta_schedule,
    heuristic,
    spatial_angle,
    step_distance,
    target_distance,
    transition_probabilities,
)
from planners.aco_pheromone import (
    best_path_distance,
    deposits,
    global_update,
    local_update,
    normal_volatilisation,
)

E = math.e


# ---------------------------------------------------------------- eq. 2: both readings pinned
def test_described_schedule_alpha_rises_beta_falls() -> None:
    r = np.array([0.0, 50.0, 100.0])
    alpha = alpha_schedule(r, 100, 3.0, 1.36)
    beta = beta_schedule(r, 100, 5.0, 1.36)
    np.testing.assert_allclose(alpha, [3 / 2.36, 3 / (1 + 1.36 * E**-0.5), 3 / (1 + 1.36 / E)], rtol=1e-12)
    np.testing.assert_allclose(beta, [5 / 2.36, 5 / (1 + 1.36 * E**0.5), 5 / (1 + 1.36 * E)], rtol=1e-12)
    np.testing.assert_allclose(
        [alpha[0], alpha[-1], beta[0], beta[-1]], [1.271186, 1.999579, 2.118644, 1.064540], atol=1e-6
    )
    assert np.all(np.diff(alpha) > 0) and np.all(np.diff(beta) < 0)


def test_literal_schedule_both_fall() -> None:
    r = np.array([0.0, 100.0])
    alpha = alpha_schedule(r, 100, 3.0, 1.36, "literal")
    beta = beta_schedule(r, 100, 5.0, 1.36, "literal")
    np.testing.assert_allclose(alpha, [1.271186, 0.638724], atol=1e-6)
    np.testing.assert_allclose(beta, [2.118644, 1.064540], atol=1e-6)
    with pytest.raises(ValueError, match="schedule"):
        alpha_schedule(1, 100, 3.0, 1.36, "constant")


# ---------------------------------------------------------------- eqs. 3-8
def test_distances() -> None:
    assert step_distance(np.array([0.0, 0, 0]), np.array([3.0, 4, 12])) == pytest.approx(13.0)
    np.testing.assert_allclose(target_distance(np.array([[0.0, 0, 0], [1, 2, 2]]), np.array([1.0, 2, 2])), [3.0, 0.0])


def test_spatial_angle_is_zero_when_heading_at_the_goal() -> None:
    p, q = np.array([0.0, 0, 0]), np.array([1.0, 0, 0])
    assert spatial_angle(p, q, np.array([5.0, 0, 0])) == pytest.approx(0.0)
    assert spatial_angle(p, q, np.array([1.0, 3, 0])) == pytest.approx(math.pi / 2)
    assert spatial_angle(p, q, np.array([2.0, 1, 0])) == pytest.approx(math.pi / 4)
    assert spatial_angle(p, q, np.array([-3.0, 0, 0])) == pytest.approx(math.pi)
    assert spatial_angle(p, q, q) == pytest.approx(0.0)  # at the goal: defined as 0


def test_angle_coefficient_and_factor() -> None:
    np.testing.assert_allclose(angle_coefficient(np.array([0, 5, 10]), 10, 0.25), [0.25, 0.625, 1.0])
    assert angle_factor(0.5, 0.25, 0.625) == pytest.approx(0.625 / 0.75)
    assert np.isfinite(angle_factor(0.0, 0.0, 1.0))


def test_heuristic_and_transition() -> None:
    eta = heuristic(
        np.array([True, False, True]), np.array([2.0, 2, 4]), np.array([4.0, 4, 5]), np.array([0.8, 0.8, 1])
    )
    np.testing.assert_allclose(eta, [0.1, 0.0, 0.05])
    np.testing.assert_allclose(transition_probabilities(np.ones(3), eta, 1.0, 1.0), [2 / 3, 0, 1 / 3])
    np.testing.assert_allclose(transition_probabilities(np.array([1.0, 1, 2]), eta, 1.0, 1.0), [0.5, 0, 0.5])
    big = transition_probabilities(np.ones(3), eta, 1.0, 900.0)  # log space: no overflow
    np.testing.assert_allclose(big, [1, 0, 0], atol=1e-200)
    assert not transition_probabilities(np.ones(2), np.zeros(2), 1, 1).any()


# ---------------------------------------------------------------- eqs. 9-13
def test_local_update_closed_form_equals_repeated_updates() -> None:
    tau = np.array([2.0, 0.5, 3.0])
    out = local_update(tau, np.array([0, 1, 2]), 0.1, 1.2)
    once = 0.9 * 3.0 + 0.1 * 1.2
    np.testing.assert_allclose(out, [2.0, 0.9 * 0.5 + 0.12, 0.9 * once + 0.12])


def test_deposits_and_global_update() -> None:
    d = deposits(4, np.array([1, 1, 3, -1, 2]), np.array([100.0, 300.0, 150.0, 50.0, np.inf]), 300.0)
    np.testing.assert_allclose(d, [0.0, 4.0, 0.0, 2.0])
    np.testing.assert_allclose(global_update(np.ones(4), d, 0.1), [0.9, 1.3, 0.9, 1.1])
    np.testing.assert_allclose(global_update(np.ones(2), np.array([2.0, 2]), np.array([0.0, 0.5])), [1.0, 1.5])


def test_normal_volatilisation() -> None:
    peak = 0.5 / math.sqrt(2 * math.pi)
    np.testing.assert_allclose(normal_volatilisation(np.array([0.0, 1.0]), 0.5, 1.0, 0.0), [peak, peak * E**-0.5])
    assert normal_volatilisation(0.0, 0.5, 1.0, 0.0) == pytest.approx(0.199471, abs=1e-6)


def test_best_path_distance() -> None:
    pts = np.array([[0.0, 0, 0], [3, 4, 0], [0, 0, 10]])
    np.testing.assert_allclose(best_path_distance(pts, pts[0], 10.0), [0.0, 0.5, 1.0])
