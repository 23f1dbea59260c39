"""Throughput of the Python faces against the Rust core alone: env-steps per second.

Measures, alternating them in every repeat so that machine noise hits all alike:

- ``HexapodVecEnv``: the SB3 VecEnv (``step_async`` + ``step_wait``, infos included);
- ``HexapodVectorEnv``: the Gymnasium vector env;
- ``VecCore``: the binding alone, stepped in a tight loop with a preallocated action array;
- ``Rust``: ``env-core/examples/bench_vec.rs``, no Python at all (skipped if not built:
  ``cargo build --release -p env-core --example bench_vec``; ``make bench-python`` does it).

Zero actions (the paper's gait) on the ``straight`` task; prints a markdown table of
medians. ``python baselines/bench.py --num-envs 64 --threads 2 --repeats 5``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import hexapod_gym
from hexapod_gym import HexapodVectorEnv, VecCore

ROOT = Path(__file__).resolve().parent.parent
RUST_BENCH = ROOT / "target" / "release" / "examples" / "bench_vec"


def timed(step: Callable[[], object], steps: int, warmup: int, num_envs: int) -> float:
    """Env-steps per second of ``steps`` calls of ``step`` after ``warmup`` calls."""
    for _ in range(warmup):
        step()
    start = time.perf_counter()
    for _ in range(steps):
        step()
    return num_envs * steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="straight")
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=200, help="timed batch steps per repeat")
    parser.add_argument("--warmup", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    n, threads = args.num_envs, args.threads
    actions = np.zeros((n, hexapod_gym.ACTION_DIM), dtype=np.float32)

    from hexapod_gym.sb3 import HexapodVecEnv

    sb3 = HexapodVecEnv(num_envs=n, task=args.task, num_threads=threads, seed=0)
    sb3.reset()
    vector = HexapodVectorEnv(num_envs=n, task=args.task, num_threads=threads, seed=0)
    vector.reset()
    core = VecCore(hexapod_gym.Config(args.task), n, threads, 0)

    def rust() -> float:
        cmd = [str(RUST_BENCH), args.task, str(n), str(threads), str(args.steps), str(args.warmup)]
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        return float(out.split()[-1])

    faces: dict[str, Callable[[], float]] = {
        "HexapodVecEnv (SB3)": lambda: timed(lambda: sb3.step(actions), args.steps, args.warmup, n),
        "HexapodVectorEnv (Gymnasium)": lambda: timed(
            lambda: vector.step(actions), args.steps, args.warmup, n
        ),
        "VecCore (binding alone)": lambda: timed(
            lambda: core.step(actions), args.steps, args.warmup, n
        ),
    }
    if RUST_BENCH.exists():
        faces["Rust VecEnv (no Python)"] = rust
    else:
        print(f"note: {RUST_BENCH} not built, Rust column skipped")
    results: dict[str, list[float]] = {name: [] for name in faces}
    for _ in range(args.repeats):
        for name, run in faces.items():
            results[name].append(run())

    reference = "Rust VecEnv (no Python)" if RUST_BENCH.exists() else "VecCore (binding alone)"
    ref = statistics.median(results[reference])
    print(
        f"\n{args.task}, N = {n}, {threads} threads, {args.steps} steps x {args.repeats} repeats "
        f"(alternated), hexapod_gym {hexapod_gym.__version__}\n"
    )
    print(f"| Face | env-steps/s (median) | min | max | cost vs {reference.split(' (')[0]} |")
    print("|---|---|---|---|---|")
    for name, values in results.items():
        median = statistics.median(values)
        cost = (ref / median - 1.0) * 100.0
        print(
            f"| {name} | {median:,.0f} | {min(values):,.0f} | {max(values):,.0f} | {cost:+.1f} % |"
        )


if __name__ == "__main__":
    main()
