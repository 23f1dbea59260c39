"""Several training runs' learning curves in one figure (their ``train.json``).

Each run's periodic evaluation (success rate and return against training wall
minutes, as its own ``curve.png``), one line per run, the analytic gait's
figure (the first run's) beside them: how a recipe behaves over training seeds.

Usage::

    python -m baselines.train.curves runs/train_stairs_s0 runs/train_stairs_s1 \\
        runs/train_stairs_s2 --out docs/frames/stairs_v1_curves.png
    # recipes compared on one seed, against env steps, up to the same budget:
    python -m baselines.train.curves runs/a runs/b --against steps --until 1999872 --out c.png
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import tyro

from baselines.train.ppo import plot_curve


@dataclass
class Args:
    """Several training runs' learning curves in one figure."""

    runs: tyro.conf.Positional[list[Path]]
    """run folders holding train.json."""
    out: Path
    """the PNG to write."""
    against: Literal["wall", "steps"] = "wall"
    """the x axis: training wall minutes, or env steps."""
    until: int | None = None
    """only the evaluations up to this many env steps."""


def main(args: Args) -> None:
    records = {run: json.loads((run / "train.json").read_text()) for run in args.runs}
    until = args.until if args.until is not None else float("inf")
    histories = {
        f"seed {r['args']['seed']} ({run.name})": [
            h for h in r["history"] if h["timesteps"] <= until
        ]
        for run, r in records.items()
    }
    plot_curve(histories, next(iter(records.values()))["gait"], args.out, args.against)
    print(args.out)


if __name__ == "__main__":
    main(tyro.cli(Args))
