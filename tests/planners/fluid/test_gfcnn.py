"""G-FCNN: structure (Fig. 8, eqs. 10-12), the error of eq. 13, learning, save/load, the labeller, the user CSV
loader and the agreement of the shipped weights with the labeller on held-out bundles."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from planners.fluid.gfcnn import (
    DEFAULT_MODEL,
    GFCNN,
    TrainConfig,
    accuracy,
    gfcnn_loss,
    load_model,
    read_model,
    save_model,
)
from planners.fluid.gfcnn import train as train_gfcnn
from planners.fluid.labels import label_bundle, load_csv
from planners.fluid.training import generate_training_data


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    """Tiny tensors: one thread is fastest and spares the CPUs shared with other test runs."""
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def test_structure_matches_the_paper() -> None:
    m = GFCNN()
    assert m.rules.shape == (625, 4) and m.weights.shape == (5, 625)
    assert torch.allclose(m.centres[2], torch.tensor([0.1, 0.3, 0.5, 0.7, 0.9]))
    assert torch.all(m.widths == 0.2) and torch.all(m.weights == 1.0)
    f = torch.rand(7, 4)
    mu = m.memberships(f)
    alpha = m.rule_strengths(f)
    for j in (0, 1, 77, 624):  # eq. 11: the min over the rule's four memberships
        expect = torch.stack([mu[:, k, m.rules[j, k]] for k in range(4)], 1).min(dim=1).values
        assert torch.allclose(alpha[:, j], expect)
    assert m(f).shape == (7, 5)


def test_loss_is_zero_when_right_and_pushes_the_right_grade_up() -> None:
    y = torch.tensor([[3.0, 1.0, 0.0, 0.0, 0.0]], requires_grad=True)
    assert gfcnn_loss(y, torch.tensor([0]), 1.0, 1.0).item() == 0.0
    loss = gfcnn_loss(y, torch.tensor([2]), 1.0, 1.0)
    assert loss.item() == pytest.approx(0.5 * ((3 + 1 - 0) ** 2 + (0 - 1 - 3) ** 2))
    loss.backward()
    assert y.grad[0, 2] < 0 and y.grad[0, 0] > 0 and y.grad[0, 1] == 0  # descent raises y_true, lowers the winner


def test_learns_a_known_grading() -> None:
    rng = np.random.default_rng(0)
    f = rng.uniform(0, 1, (300, 4))
    grades = (1 + np.minimum(4, np.floor(5 * (0.6 * f[:, 0] + 0.4 * f[:, 1])))).astype(int)
    m = GFCNN()
    history = train_gfcnn(m, f, grades, TrainConfig(iterations=150))
    assert history[0] < 0.4 and accuracy(m, f, grades) > 0.8


def test_save_load_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    f = rng.uniform(0, 1, (50, 4))
    m = GFCNN()
    train_gfcnn(m, f, rng.integers(1, 6, 50), TrainConfig(iterations=5))
    path = tmp_path / "w.pt"
    save_model(m, path, {"seed": 1})
    back = read_model(path)
    with torch.no_grad():
        assert torch.equal(back(torch.as_tensor(f, dtype=torch.float32)), m(torch.as_tensor(f, dtype=torch.float32)))
    assert torch.load(path, weights_only=True)["meta"] == {"seed": 1}
    with pytest.raises(FileNotFoundError, match=r"train_gfcnn\.py"):
        read_model(tmp_path / "missing.pt")


def test_labeller_prefers_less_energy_spent_and_more_distance() -> None:
    energy = np.array([1.0e6, 1.1e6, 1.5e6, 2.0e6])  # E (J) spent: lower is better
    g = label_bundle(energy, np.zeros(4))
    assert g[0] == 1 and g[-1] == 4 and np.all(np.diff(g) >= 0)  # energy alone reaches 0.7: grade IV
    assert np.all(label_bundle(np.full(3, 1e6), np.array([0.0, 0.5, 1.0])) == [1, 1, 2])


def test_shipped_weights_agree_with_the_labeller_on_held_out_bundles() -> None:
    if not DEFAULT_MODEL.is_file():
        pytest.skip(f"{DEFAULT_MODEL} not trained yet")
    f, grades, _ = generate_training_data(np.random.default_rng(2026), 8)  # seeds never used in training
    pred = load_model().grade(f)
    exact, within1 = np.mean(pred == grades), np.mean(np.abs(pred - grades) <= 1)
    assert len(grades) > 50 and exact > 0.4 and within1 > 0.85, (exact, within1)


def _csv(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "grades.csv"
    p.write_text(text)
    return p


def test_csv_loader(tmp_path: Path) -> None:
    f, g = load_csv(_csv(tmp_path, "f1,f2,f3,f4,grade,note\n0.1,0.2,0.3,0.4,1,a\n1,0,0.5,0.5,5,b\n"))
    assert f.shape == (2, 4) and list(g) == [1, 5]
    with pytest.raises(ValueError, match=r"missing column\(s\) \['f4'\]"):
        load_csv(_csv(tmp_path, "f1,f2,f3,grade\n0.1,0.2,0.3,1\n"))
    with pytest.raises(ValueError, match="row 3, column 'f2': 'x' is not a number"):
        load_csv(_csv(tmp_path, "f1,f2,f3,f4,grade\n0.1,0.2,0.3,0.4,1\n0.1,x,0.3,0.4,1\n"))
    with pytest.raises(ValueError, match=r"row 2, column 'f3': 1.5 is outside \[0.0, 1.0\]"):
        load_csv(_csv(tmp_path, "f1,f2,f3,f4,grade\n0.1,0.2,1.5,0.4,1\n"))
    with pytest.raises(ValueError, match="row 2, column 'grade'"):
        load_csv(_csv(tmp_path, "f1,f2,f3,f4,grade\n0.1,0.2,0.5,0.4,2.5\n"))
    with pytest.raises(ValueError, match="no data rows"):
        load_csv(_csv(tmp_path, "f1,f2,f3,f4,grade\n"))
    with pytest.raises(ValueError, match="not found"):
        load_csv(tmp_path / "nope.csv")


class _NotWeights:
    """A pickled object that ``weights_only=True`` refuses."""


def test_a_file_that_is_not_weights_is_a_value_error_naming_it(tmp_path: Path) -> None:
    text = tmp_path / "notes.pt"
    text.write_text("not a tensor file\n")
    pickled = tmp_path / "object.pt"
    torch.save({"state_dict": _NotWeights(), "shape": (4, 5, 5)}, pickled)
    other = tmp_path / "other.pt"
    torch.save({"weights": torch.zeros(3)}, other)
    for path in (text, pickled, other):
        with pytest.raises(ValueError, match="is not a G-FCNN weights file") as info:
            read_model(path)
        assert str(path) in str(info.value) and "weights_only=False" not in str(info.value)


def test_a_missing_weights_file_is_reported_up_front_even_when_no_streamline_survives(tmp_path: Path) -> None:
    from planners import plan
    from uav_env.world.presets import load_scenario

    s = load_scenario("fluid-paper")
    assert not plan("fluid", s, seed=0, evaluator="labeller", n_streamlines=2, max_steps=1).success  # none survives
    with pytest.raises(FileNotFoundError, match=r"missing\.pt"):
        plan("fluid", s, seed=0, model_path=str(tmp_path / "missing.pt"), n_streamlines=2, max_steps=1)


def test_paper_grades_are_a_function_of_the_four_objectives() -> None:
    from planners.fluid.labels import PAPER_WEIGHTS, paper_grades

    f = np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0], [0.5, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]])
    assert list(paper_grades(f)) == [1, 5, 1 + int(5 * 0.5 * PAPER_WEIGHTS[0]), 1 + int(5 * 0.3)]
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 1, (200, 4))
    assert np.array_equal(paper_grades(x), paper_grades(x.copy()))  # nothing but f enters
    with pytest.raises(ValueError, match="weights"):
        paper_grades(f, (0.5, 0.5, 0.5, 0.5))


def test_shipped_paper_setting_weights_reproduce_the_expert_grades() -> None:
    from planners.fluid.labels import paper_grades

    path = DEFAULT_MODEL.with_name("gfcnn_paper.pt")
    if not path.is_file():
        pytest.skip(f"{path} not trained yet")
    f, _, _ = generate_training_data(np.random.default_rng(2026), 8)  # seeds never used in training
    assert accuracy(load_model(path), f, paper_grades(f)) > 0.75
