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

import argparse
import json
from pathlib import Path

from baselines.train.ppo import plot_curve


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="+", help="run folders holding train.json")
    parser.add_argument("--out", type=Path, required=True, help="the PNG to write")
    parser.add_argument("--against", choices=("wall", "steps"), default="wall", help="the x axis")
    parser.add_argument("--until", type=int, help="only evaluations up to this many env steps")
    args = parser.parse_args()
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
    main()
