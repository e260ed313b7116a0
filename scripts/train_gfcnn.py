"""Train the G-FCNN path evaluator and write its weights (default: the shipped ``planners/fluid/models/gfcnn.pt``).

Data: bundles on fluid-paper variants and random Jacksboro windows graded by the labeller
(``planners.fluid.labels``; ``--labels paper``: the paper's setting, grades a function of f1-f4 alone, written to
``gfcnn_paper.pt`` by default), or your own grades (``--csv``, columns f1,f2,f3,f4,grade). Every ``--holdout``-th
bundle (or CSV row) is held out; the script prints the training accuracy and the held-out agreement with the
labels. The weights are written atomically with the seed and the configuration beside them (``.json``).

    python scripts/train_gfcnn.py --bundles 120 --iterations 3000 --seed 0
    python scripts/train_gfcnn.py --labels paper --bundles 120 --iterations 2000
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bundles", type=int, default=120, help="bundles to generate (default 120, ~2000 samples)")
    ap.add_argument("--streamlines", type=int, default=34, help="streamlines per bundle (default 34)")
    ap.add_argument("--iterations", type=int, default=3000, help="full-batch training iterations (default 3000)")
    ap.add_argument("--lr", type=float, default=1.0, help="learning rate of the rule weights (default 1.0)")
    ap.add_argument("--lr-fuzzy", type=float, default=0.01, help="learning rate of centres and widths (0.01)")
    ap.add_argument("--holdout", type=int, default=5, help="hold out every k-th bundle / row (default 5)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the data generator (default 0)")
    ap.add_argument("--csv", type=Path, default=None, help="train on this CSV of f1,f2,f3,f4,grade instead")
    ap.add_argument("--labels", choices=("labeller", "paper"), default="labeller", help="grades of the bundles")
    ap.add_argument(
        "--out", type=Path, default=None, help="weights file (default: the shipped gfcnn.pt or gfcnn_paper.pt)"
    )
    ap.add_argument("--threads", type=int, default=1, help="torch CPU threads (default 1)")
    args = ap.parse_args(argv)
    if args.holdout < 2:
        ap.error(f"--holdout={args.holdout} must be >= 2")

    import torch
    from tqdm import tqdm

    from planners.fluid.gfcnn import DEFAULT_MODEL, GFCNN, TrainConfig, accuracy, save_model, train
    from planners.fluid.labels import load_csv, paper_grades
    from planners.fluid.training import generate_training_data
    from uav_env.io.atomic import atomic_path

    if args.out is None:
        args.out = DEFAULT_MODEL if args.labels == "labeller" else DEFAULT_MODEL.with_name("gfcnn_paper.pt")
    torch.set_num_threads(args.threads)
    t0 = time.perf_counter()
    if args.csv is not None:
        f, grades = load_csv(args.csv)
        groups = np.arange(len(grades))
        source = str(args.csv)
    else:
        rng = np.random.default_rng(args.seed)
        with tqdm(total=args.bundles, desc="bundles", unit="bundle") as bar:
            f, grades, groups = generate_training_data(
                rng, args.bundles, args.streamlines, progress=lambda _b: bar.update(1)
            )
        source = "labeller on generated bundles (fluid-paper variants, Jacksboro windows)"
        if args.labels == "paper":
            grades = paper_grades(f)
            source = "paper setting: grades a function of f1-f4 (labels.paper_grades) on generated bundles"
    held = groups % args.holdout == 0
    print(f"{len(grades)} samples ({int(held.sum())} held out), grades 1..5: {np.bincount(grades, minlength=6)[1:]}")
    model = GFCNN()
    cfg = TrainConfig(iterations=args.iterations, lr=args.lr, lr_fuzzy=args.lr_fuzzy)
    with tqdm(total=args.iterations, desc="training", unit="it") as bar:

        def progress(it: int, acc: float) -> None:
            bar.update(1)
            if it % 50 == 0:
                bar.set_postfix(acc=f"{acc:.3f}")

        history = train(model, f[~held], grades[~held], cfg, progress)
    train_acc = accuracy(model, f[~held], grades[~held])
    pred = model.grade(f[held])
    held_acc = float(np.mean(pred == grades[held]))
    within1 = float(np.mean(np.abs(pred - grades[held]) <= 1))
    print(f"initial training accuracy {history[0]:.3f}" if history else "no iterations")
    print(f"training accuracy {train_acc:.3f} on {int((~held).sum())} samples after {args.iterations} iterations")
    print(f"held-out agreement {held_acc:.3f} exact, {within1:.3f} within one grade ({int(held.sum())} samples)")
    meta = {
        "seed": args.seed,
        "bundles": args.bundles,
        "streamlines": args.streamlines,
        "iterations": args.iterations,
        "lr": args.lr,
        "lr_fuzzy": args.lr_fuzzy,
        "holdout": args.holdout,
        "source": source,
        "labels": args.labels,
        "n_samples": len(grades),
        "train_accuracy": train_acc,
        "heldout_agreement": held_acc,
        "heldout_within_one": within1,
        "seconds": time.perf_counter() - t0,
    }
    save_model(model, args.out, meta)
    with atomic_path(args.out.with_suffix(".json")) as tmp:
        tmp.write_text(json.dumps(meta, indent=2) + "\n")
        tmp.chmod(0o644)
    print(f"wrote {args.out} and {args.out.with_suffix('.json')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
