"""Throughput of the Python faces against the Rust core alone: env-steps per second.

Measures, alternating them in every repeat so that machine noise hits all alike:

- ``HexapodVecEnv``: the SB3 VecEnv (``step_async`` + ``step_wait``, infos included);
- ``HexapodVectorEnv``: the Gymnasium vector env;
- ``VecCore``: the binding alone, stepped in a tight loop with a preallocated action array;
- ``Rust``: ``env-core/examples/bench_vec.rs``, no Python at all (skipped if not built:
  ``cargo build --release -p env-core --example bench_vec``; ``make bench-python`` does it).

On a shared 2-core machine the throughputs vary by 10 % or more between runs, so it
also times each face's Python layer alone (the core replaced by one that replays a
recorded step): a single-threaded cost that noise hardly moves, given per step and as
a share of the core's median step time.

Zero actions (the paper's gait) on the ``straight`` task, each repeat from a fresh
reset so that every face steps the same physics; prints a markdown table of medians:
``python -m baselines.bench.faces --num-envs 64 --threads 2 --repeats 5``.
"""

from __future__ import annotations

import statistics
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import tyro

import hexapod_gym
from hexapod_gym import HexapodVectorEnv, VecCore

ROOT = Path(__file__).resolve().parents[2]
RUST_BENCH = ROOT / "target" / "release" / "examples" / "bench_vec"


def timed(step: Callable[[], object], steps: int, warmup: int, num_envs: int) -> float:
    """Env-steps per second of ``steps`` calls of ``step`` after ``warmup`` calls."""
    for _ in range(warmup):
        step()
    start = time.perf_counter()
    for _ in range(steps):
        step()
    return num_envs * steps / (time.perf_counter() - start)


def rust_env_steps_per_s(task: str, num_envs: int, threads: int, steps: int, warmup: int) -> float:
    """Env-steps per second of ``env-core/examples/bench_vec.rs`` (zero actions, seed 0)."""
    cmd = [str(RUST_BENCH), task, str(num_envs), str(threads), str(steps), str(warmup)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return float(out.split()[-1])


class Replay:
    """Stands in for a VecCore: every step returns one recorded ``Batch`` (no episode ends)."""

    def __init__(self, core: VecCore, actions: np.ndarray):
        self.batch = core.step(actions)
        self.core = core
        self.num_envs = core.num_envs

    def step(self, actions: np.ndarray) -> object:
        return self.batch

    def __getattr__(self, name: str) -> object:
        return getattr(self.core, name)


@dataclass
class Args:
    """Throughput of the Python faces against the Rust core alone."""

    task: str = "straight"
    num_envs: int = 64
    threads: int = 2
    steps: int = 200
    """timed batch steps per repeat."""
    warmup: int = 20
    repeats: int = 5


def main(args: Args) -> None:
    n, threads = args.num_envs, args.threads
    actions = np.zeros((n, hexapod_gym.ACTION_DIM), dtype=np.float32)

    from hexapod_gym.sb3 import HexapodVecEnv

    sb3 = HexapodVecEnv(num_envs=n, task=args.task, num_threads=threads, seed=0)
    sb3.reset()
    vector = HexapodVectorEnv(num_envs=n, task=args.task, num_threads=threads, seed=0)
    vector.reset()
    core = VecCore(hexapod_gym.Config(args.task), n, threads, 0)

    def rust() -> float:
        return rust_env_steps_per_s(args.task, n, threads, args.steps, args.warmup)

    # Every face starts each repeat from the same reset, as the Rust example does, so
    # that all of them step the same physics (the first warmup + steps of an episode).
    def sb3_face() -> float:
        sb3.seed(0)
        sb3.reset()
        return timed(lambda: sb3.step(actions), args.steps, args.warmup, n)

    def vector_face() -> float:
        vector.reset(seed=0)
        return timed(lambda: vector.step(actions), args.steps, args.warmup, n)

    def core_face() -> float:
        core.reset(0)
        return timed(lambda: core.step(actions), args.steps, args.warmup, n)

    faces: dict[str, Callable[[], float]] = {
        "HexapodVecEnv (SB3)": sb3_face,
        "HexapodVectorEnv (Gymnasium)": vector_face,
        "VecCore (binding alone)": core_face,
    }
    if RUST_BENCH.exists():
        faces["Rust VecEnv (no Python)"] = rust
    else:
        print(f"note: {RUST_BENCH} not built, Rust column skipped")
    results: dict[str, list[float]] = {name: [] for name in faces}
    for _ in range(args.repeats):
        for name, run in faces.items():
            results[name].append(run())

    layers: dict[str, float] = {}
    alone: dict[str, HexapodVecEnv | HexapodVectorEnv] = {
        "HexapodVecEnv": HexapodVecEnv(num_envs=n, task=args.task, num_threads=threads, seed=0),
        "HexapodVectorEnv": HexapodVectorEnv(n, args.task, num_threads=threads, seed=0),
    }
    for name, face in alone.items():
        face.reset()
        replay = Replay(VecCore(hexapod_gym.Config(args.task), n, threads, 0), actions)
        face._core = replay  # type: ignore[assignment]

        def step(face: HexapodVecEnv | HexapodVectorEnv = face) -> object:
            return face.step(actions)

        steps_per_s = [timed(step, 10 * args.steps, args.warmup, 1) for _ in range(args.repeats)]
        layers[name] = 1e6 / statistics.median(steps_per_s)
    core_us = 1e6 * n / statistics.median(results["VecCore (binding alone)"])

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

    print(f"\nPython layer alone (core replaced by a replayed step), core step {core_us:.0f} us:\n")
    for name, us in layers.items():
        print(f"- {name}: {us:.0f} us per step = {100 * us / core_us:.1f} % of the core's step")


if __name__ == "__main__":
    main(tyro.cli(Args))
