"""G-FCNN, the Generalized Fuzzy Competitive Neural Network of the fluid-flow paper (seed section 4, Fig. 8).

Layers: (1) 4 inputs, the sub-objectives f1..f4 normalised by eq. 9; (2) 5 Gaussian fuzzy sets per input,
mu_kl = exp(-(f_k - c_kl)^2 / sigma_kl^2) (eq. 10), centres 0.1 ... 0.9 and widths 0.2 at the start;
(3) 625 rule nodes alpha_j = min_k mu_{k, i_k(j)} over every combination of one set per input (eq. 11);
(4) a competitive layer of r = 5 grades, y_i = sum_j w_ij alpha_j (eq. 12), weights 1 at the start; the winner
(largest y_i) is the grade, 1 = best.

Learning (eqs. 13-14): for a wrongly graded sample, E = 1/2 [(y_max + alpha - y_true)^2 + (y_min - beta -
y_winner)^2] (0 when right), y_max and y_min taken as constants, gradient descent with rate eta on w, c and
sigma (autograd gives eq. 14's derivatives, the min passing its gradient to the arg-min set only). alpha and
beta start at 1 and shrink as the accuracy grows: alpha = beta = max(1 - accuracy, 0.05).
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from planners.torch_threads import single_threaded

DEFAULT_MODEL = Path(__file__).resolve().parent / "models" / "gfcnn.pt"
N_INPUTS, N_SETS, N_GRADES = 4, 5, 5


class GFCNN(torch.nn.Module):
    """The network; ``forward`` maps (N, 4) normalised objectives to (N, 5) competitive-layer inputs y."""

    def __init__(self, n_inputs: int = N_INPUTS, n_sets: int = N_SETS, n_grades: int = N_GRADES) -> None:
        super().__init__()
        self.n_inputs, self.n_sets, self.n_grades = n_inputs, n_sets, n_grades
        centres = torch.linspace(0.1, 0.9, n_sets, dtype=torch.float32).repeat(n_inputs, 1)
        self.centres = torch.nn.Parameter(centres)  # (4, 5)
        self.widths = torch.nn.Parameter(torch.full((n_inputs, n_sets), 0.2, dtype=torch.float32))
        self.weights = torch.nn.Parameter(torch.ones(n_grades, n_sets**n_inputs, dtype=torch.float32))  # (5, 625)
        rules = torch.cartesian_prod(*[torch.arange(n_sets)] * n_inputs).reshape(-1, n_inputs)
        self.register_buffer("rules", rules)  # (625, 4): the fuzzy set of each input in each rule

    def memberships(self, f: torch.Tensor) -> torch.Tensor:
        """(N, 4) -> (N, 4, 5) Gaussian memberships (eq. 10)."""
        return torch.exp(-((f[:, :, None] - self.centres[None]) ** 2) / self.widths[None] ** 2)

    def rule_strengths(self, f: torch.Tensor) -> torch.Tensor:
        """(N, 4) -> (N, 625) alpha_j = min over the inputs of the rule's memberships (eq. 11)."""
        mu = self.memberships(f)
        alpha = mu[:, 0]
        for k in range(1, self.n_inputs):  # pairwise minima in the order of ``rules`` (first input slowest)
            alpha = torch.minimum(alpha[:, :, None], mu[:, k, None, :]).reshape(len(f), -1)
        return alpha

    def forward(self, f: torch.Tensor) -> torch.Tensor:
        return self.rule_strengths(f) @ self.weights.T  # eq. 12

    def grade(self, f: np.ndarray) -> np.ndarray:
        """(N, 4) normalised objectives (numpy) -> (N,) int grades 1..5."""
        x = torch.as_tensor(np.asarray(f, dtype=np.float32).reshape(-1, self.n_inputs))
        with torch.no_grad(), single_threaded():  # a bundle's pass is well under a millisecond; a thread pool on
            # shared CPUs took 15 ms (same outputs, bit for bit)
            return self(x).argmax(dim=1).numpy().astype(np.int64) + 1


def gfcnn_loss(y: torch.Tensor, labels: torch.Tensor, alpha: float, beta: float) -> torch.Tensor:
    """Eq. 13 summed over the samples: (N, 5) outputs y, (N,) labels 0..4 (grade - 1)."""
    winner = y.argmax(dim=1)
    wrong = (winner != labels).to(y.dtype)
    y_max, y_min = y.max(dim=1).values.detach(), y.min(dim=1).values.detach()
    y_true = y.gather(1, labels[:, None])[:, 0]
    y_win = y.gather(1, winner[:, None])[:, 0]
    return 0.5 * (wrong * ((y_max + alpha - y_true) ** 2 + (y_min - beta - y_win) ** 2)).sum()


@dataclass(frozen=True)
class TrainConfig:
    """Training: ``iterations`` full-batch steps of gradient descent (eq. 14) on the mean of eq. 13 over the
    samples, at rate ``lr`` for the weights w and ``lr_fuzzy`` for the centres c and widths sigma (one eta for
    all diverges: the fuzzy sets collapse before the weights learn); widths kept >= ``min_width``."""

    iterations: int = 3000
    lr: float = 2.0
    lr_fuzzy: float = 0.02
    min_width: float = 0.05

    def __post_init__(self) -> None:
        if not isinstance(self.iterations, int) or self.iterations < 0:
            raise ValueError(f"iterations={self.iterations!r} must be an integer >= 0")
        for name in ("lr", "lr_fuzzy", "min_width"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be > 0")


def accuracy(model: GFCNN, f: np.ndarray, grades: np.ndarray) -> float:
    """Share of samples whose grade the network reproduces."""
    return float(np.mean(model.grade(f) == np.asarray(grades)))


def train(
    model: GFCNN,
    f: np.ndarray,
    grades: np.ndarray,
    config: TrainConfig = TrainConfig(),
    progress: Callable[[int, float], None] | None = None,
) -> list[float]:
    """Train in place on (N, 4) objectives and (N,) grades 1..5; returns the accuracy after each iteration
    (``progress(iteration, accuracy)`` is called on the way). Deterministic: full batch, no sampling."""
    x = torch.as_tensor(np.asarray(f, dtype=np.float32))
    labels = torch.as_tensor(np.asarray(grades, dtype=np.int64) - 1)
    if x.ndim != 2 or x.shape[1] != model.n_inputs or len(x) != len(labels) or len(x) == 0:
        raise ValueError(f"f must be (N, {model.n_inputs}) and grades (N,), got {tuple(x.shape)} and {len(labels)}")
    if labels.min() < 0 or labels.max() >= model.n_grades:
        raise ValueError(f"grades must lie in 1..{model.n_grades}")
    groups = [{"params": [model.weights], "lr": config.lr}, {"params": [model.centres, model.widths]}]
    opt = torch.optim.SGD(groups, lr=config.lr_fuzzy)
    history: list[float] = []
    for it in range(config.iterations):
        y = model(x)
        acc = float((y.argmax(dim=1) == labels).double().mean())
        history.append(acc)
        if progress is not None:
            progress(it, acc)
        margin = max(1.0 - acc, 0.05)
        loss = gfcnn_loss(y, labels, margin, margin) / len(x)
        opt.zero_grad()
        loss.backward()
        opt.step()
        with torch.no_grad():
            model.widths.clamp_(min=config.min_width)
    return history


def save_model(model: GFCNN, path: str | os.PathLike[str], meta: dict | None = None) -> None:
    """Write the parameters (and ``meta``) with ``torch.save`` to ``path`` atomically."""
    from uav_env.io.atomic import atomic_path

    blob = {"state_dict": model.state_dict(), "shape": (model.n_inputs, model.n_sets, model.n_grades)}
    blob["meta"] = dict(meta or {})
    with atomic_path(path) as tmp:
        torch.save(blob, tmp)
        os.chmod(tmp, 0o644)  # package data: readable by all (the temporary file is created 0600)


def read_model(path: str | os.PathLike[str]) -> GFCNN:
    """A GFCNN from a file written by :func:`save_model`."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"G-FCNN weights {p} not found; train them with: python scripts/train_gfcnn.py")
    not_weights = f"{p} is not a G-FCNN weights file (one written by planners.fluid.gfcnn.save_model)"
    try:  # weights_only: tensors and plain containers only, never arbitrary pickled objects
        blob = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises UnpicklingError, RuntimeError, EOFError, ... by the kind of file
        raise ValueError(f"{not_weights}: {type(exc).__name__}") from None
    if not (isinstance(blob, dict) and "state_dict" in blob and "shape" in blob and len(blob["shape"]) == 3):
        raise ValueError(f"{not_weights}: no 'state_dict' and 'shape' in it")
    try:
        model = GFCNN(*(int(v) for v in blob["shape"]))
        model.load_state_dict(blob["state_dict"])
    except (RuntimeError, TypeError, ValueError) as exc:
        raise ValueError(f"{not_weights}: its parameters do not fit the shape {blob['shape']} ({exc})") from None
    model.eval()
    return model


@functools.lru_cache(maxsize=4)
def _cached(path: str, mtime: float) -> GFCNN:
    return read_model(path)


def load_model(path: str | os.PathLike[str] | None = None) -> GFCNN:
    """The G-FCNN at ``path`` (default: the weights shipped in ``planners/fluid/models/gfcnn.pt``), cached per file."""
    p = Path(path) if path is not None else DEFAULT_MODEL
    mtime = p.stat().st_mtime if p.is_file() else 0.0
    return _cached(str(p), mtime)
