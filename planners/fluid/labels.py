"""Labels for the G-FCNN: there are no expert grades here, so a labeller grades paths from the energy they
spend (the paper checks its network on energy, Table 2) and the safe distance f2, and training data come
from bundles on generated scenarios. Users may train on their own grades from a CSV (``load_csv``).

Labeller: over the feasible paths of one bundle, e = (E - E_min) / (E_max - E_min) (0 = least energy spent, E the energy
spent in joules, ``path_metrics(...).energy_j`` from the flight model and the scenario's airframe) and s = f2 normalised
(eq. 9; 0 = safest); the score ``w_energy * e + (1 - w_energy) * s`` in [0, 1] is cut into five equal intervals, grade 1
(best) ... 5. The paper's own setting, grades that are a function of f1-f4 as its experts gave them, is
:func:`paper_grades`. E is the bundle's raw f1 (``planners.fluid.bundle``: the energy spent; in the air the
objective's cost), so the labeller grades by f1 and f2. The training bundles are drawn in
``planners.fluid.training`` (this module imports no planner).
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

CSV_COLUMNS = ("f1", "f2", "f3", "f4", "grade")
PAPER_WEIGHTS = (0.4, 0.3, 0.15, 0.15)  # length, safe distance, longitudinal and lateral manoeuvres


def paper_grades(f_norm: np.ndarray, weights: tuple[float, float, float, float] = PAPER_WEIGHTS) -> np.ndarray:
    """(N,) grades 1..5 as the paper's experts give them: a function of the normalised sub-objectives (N, 4)
    f1..f4 alone (eq. 9; 0 = best), the weighted score ``weights . f`` (weights summing to 1) cut into five
    equal intervals of [0, 1]. Unlike :func:`label_bundle`, nothing the network does not see enters the grade."""
    w = np.asarray(weights, dtype=float)
    if w.shape != (4,) or np.any(w < 0) or not np.isclose(w.sum(), 1.0):
        raise ValueError(f"weights={weights!r} must be 4 non-negative numbers summing to 1")
    score = np.nan_to_num(np.asarray(f_norm, dtype=float).reshape(-1, 4)) @ w
    return (1 + np.minimum(4, np.floor(5.0 * score))).astype(np.int64)


def label_bundle(energy_j: np.ndarray, f2_norm: np.ndarray, w_energy: float = 0.7) -> np.ndarray:
    """(n,) grades 1..5 of one bundle's feasible paths from the energies they spend (J, >= 0) and normalised f2."""
    e = np.asarray(energy_j, dtype=float)
    span = e.max() - e.min() if len(e) else 0.0
    spent = (e - e.min()) / span if span > 0 else np.zeros_like(e)
    score = w_energy * spent + (1.0 - w_energy) * np.nan_to_num(np.asarray(f2_norm, dtype=float))
    return (1 + np.minimum(4, np.floor(5.0 * score))).astype(np.int64)


def load_csv(path: str | os.PathLike[str]) -> tuple[np.ndarray, np.ndarray]:
    """Read user grades: a CSV with the header f1,f2,f3,f4,grade (any column order, extra columns ignored),
    f values normalised to [0, 1] (eq. 9), grade an integer 1..5. Returns ((N, 4), (N,)). Raises ValueError
    naming the file, row and column of the first bad value."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"CSV file {p} not found")
    with p.open(newline="") as fh:
        reader = csv.DictReader(fh)
        header = [h.strip() for h in (reader.fieldnames or [])]
        missing = [c for c in CSV_COLUMNS if c not in header]
        if missing:
            raise ValueError(
                f"{p}: missing column(s) {missing}; the header must hold {list(CSV_COLUMNS)}, got {header}"
            )
        f_rows, g_rows = [], []
        for row_no, row in enumerate(reader, start=2):
            row = {(k or "").strip(): v for k, v in row.items()}
            vals = []
            for col in CSV_COLUMNS[:4]:
                vals.append(_number(p, row_no, col, row.get(col), 0.0, 1.0))
            g = _number(p, row_no, "grade", row.get("grade"), 1, 5)
            if g != int(g):
                raise ValueError(f"{p}: row {row_no}, column 'grade': {row.get('grade')!r} is not an integer 1..5")
            f_rows.append(vals)
            g_rows.append(int(g))
    if not f_rows:
        raise ValueError(f"{p}: no data rows after the header")
    return np.array(f_rows, dtype=float), np.array(g_rows, dtype=np.int64)


def _number(p: Path, row_no: int, col: str, text: str | None, lo: float, hi: float) -> float:
    try:
        v = float((text or "").strip())
    except ValueError:
        raise ValueError(f"{p}: row {row_no}, column {col!r}: {text!r} is not a number") from None
    if not (np.isfinite(v) and lo <= v <= hi):
        raise ValueError(f"{p}: row {row_no}, column {col!r}: {v} is outside [{lo}, {hi}]")
    return v
