"""Several training runs' learning curves in one figure (their ``train.json``).

Each run's periodic evaluation (success rate and return against training wall
minutes, as its own ``curve.png``), one line per run, the analytic gait's
figure (the first run's) beside them: how a recipe behaves over training seeds.

Usage::

    python -m baselines.train.curves runs/train_stairs_s0 runs/train_stairs_s1 \\
        runs/train_stairs_s2 --out docs/frames/stairs_v1_curves.png
    # recipes compared on one seed, against env steps, up to the same budget:
    python -m baselines.train.curves runs/a runs/b --against steps --until 1999872 --out c.png
    # recipes compared over seeds: the mean of each recipe's runs (a_s0, a_s1, ...)
    python -m baselines.train.curves runs/a_s* runs/b_s* --mean-by-recipe --out m.png
"""

from __future__ import annotations

import json
import re
from collections import defaultdict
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
    mean_by_recipe: bool = False
    """one line per recipe, the mean over its seeds at each evaluation: the runs whose
    folder names differ only in a trailing ``_s<seed>`` are one recipe."""


def mean_over_seeds(histories: dict[str, list[dict[str, float]]]) -> dict[str, list[dict]]:
    """The recipes' mean histories: runs grouped by folder name less ``_s<seed>``, each
    evaluation averaged over the recipe's runs, up to the last that all of them reached."""
    groups: dict[str, list[list[dict[str, float]]]] = defaultdict(list)
    for name, history in histories.items():
        groups[re.sub(r"_s\d+$", "", name)].append(history)
    means = {}
    for recipe, runs in groups.items():
        shortest = min(len(h) for h in runs)
        seeds = f"{len(runs)} seed{'s' if len(runs) > 1 else ''}"
        means[f"{recipe} ({seeds})"] = [
            {
                key: sum(h[i][key] for h in runs) / len(runs)
                for key in ("success_rate", "return", "timesteps", "wall_s")
            }
            for i in range(shortest)
        ]
    return means


def main(args: Args) -> None:
    records = {run: json.loads((run / "train.json").read_text()) for run in args.runs}
    until = args.until if args.until is not None else float("inf")
    histories = {
        run.name: [h for h in r["history"] if h["timesteps"] <= until] for run, r in records.items()
    }
    if args.mean_by_recipe:
        histories = mean_over_seeds(histories)
    else:
        seeds = {run.name: r["args"]["seed"] for run, r in records.items()}
        histories = {f"seed {seeds[name]} ({name})": h for name, h in histories.items()}
    plot_curve(histories, next(iter(records.values()))["gait"], args.out, args.against)
    print(args.out)


if __name__ == "__main__":
    main(tyro.cli(Args))
