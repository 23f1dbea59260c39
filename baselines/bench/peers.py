"""Throughput against the peers: env-steps/s and real-time factor, side by side.

The contenders, alternated within every repeat so that machine noise hits all alike:

- ``Rust VecEnv``: ``env-core/examples/bench_vec.rs`` (no Python), zero actions (the gait);
- ``HexapodVecEnv``: our SB3 VecEnv from Python (``step_async`` + ``step_wait``), zero actions;
  both for N in ``--num-envs`` (1, 16, 64, 256) on 1 and 2 threads;
- ``Gymnasium Ant-v5``: one MuJoCo env (``gymnasium.make``, wrappers included), random actions;
- ``Gymnasium Ant-v5 sync x16``: ``gymnasium.make_vec("Ant-v5", 16, vectorization_mode="sync")``;
- ``envpool Ant-v4``: 64 environments (batch 64, synchronous) on 1 and 2 threads, random actions.

The real-time factor is simulated seconds per wall second, all environments summed:
env-steps/s x the control period (ours 0.04 s: 2 physics steps of 20 ms; Ant's 0.05 s:
5 MuJoCo steps of 10 ms). Ours starts every measurement from the same reset (seed 0) so
that the Rust and the Python face step the same physics; the peers keep stepping and
reset when an episode ends (Ant's random actions end episodes early, which the timing
includes, as it includes our autoresets).

Memory: each contender is built in a fresh subprocess that reports its resident set
before and after building N environments (and stepping them a little); the Rust core's
peak resident set comes from the kernel for the example's process.

``--ppo`` also runs ``baselines/bench/ppo.py`` (SB3 PPO fps on our VecEnv against a null
VecEnv, the learner's own ceiling) and appends its table.

Usage (``make bench-peers``)::

    python -m baselines.bench.peers --repeats 5 --markdown runs/bench_peers.md
    python -m baselines.bench.peers --quick       # a smoke test: tiny sizes, one repeat
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
import tyro

from baselines.bench.faces import ROOT, RUST_BENCH, rust_env_steps_per_s, timed

# Ant's control period: frame_skip 5 x timestep 0.01 s (Ant-v4 and Ant-v5 alike).
ANT_DT_S = 0.05


@dataclass
class Contender:
    """One row of the table: how to run it once, and what one env step simulates."""

    name: str
    num_envs: int
    threads: int
    dt_s: float
    run: Callable[[], float]
    actions: str
    samples: list[float] = field(default_factory=list)

    @property
    def median(self) -> float:
        return statistics.median(self.samples)


def batch_steps(target_env_steps: int, num_envs: int) -> int:
    """Batch steps that make about ``target_env_steps`` env steps (at least 4)."""
    return max(4, round(target_env_steps / num_envs))


def ours(args: Args) -> list[Contender]:
    """Our Rust core and our SB3 VecEnv for every N and thread count."""
    import hexapod_gym
    from hexapod_gym.sb3 import HexapodVecEnv

    dt = hexapod_gym.Config(args.task).dt
    rows = []
    for threads in args.threads:
        for n in args.num_envs:
            steps = batch_steps(args.env_steps, n)
            if RUST_BENCH.exists():

                def rust(n: int = n, threads: int = threads, steps: int = steps) -> float:
                    return rust_env_steps_per_s(args.task, n, threads, steps, max(2, steps // 10))

                rows.append(Contender("Rust VecEnv", n, threads, dt, rust, "zero"))
            venv = HexapodVecEnv(num_envs=n, task=args.task, num_threads=threads, seed=0)
            zeros = np.zeros((n, hexapod_gym.ACTION_DIM), dtype=np.float32)

            def python(venv: HexapodVecEnv = venv, zeros=zeros, steps: int = steps) -> float:
                venv.seed(0)
                venv.reset()
                return timed(lambda: venv.step(zeros), steps, max(2, steps // 10), venv.num_envs)

            rows.append(Contender("HexapodVecEnv (Python)", n, threads, dt, python, "zero"))
    if not RUST_BENCH.exists():
        print(f"note: {RUST_BENCH} not built, Rust rows skipped", file=sys.stderr)
    return rows


def random_actions(rng: np.random.Generator, shape: tuple[int, ...], count: int) -> np.ndarray:
    """``count`` arrays of uniform actions in [-1, 1], drawn before timing."""
    return rng.uniform(-1.0, 1.0, (count, *shape)).astype(np.float32)


def peers(args: Args) -> list[Contender]:
    """Gymnasium's Ant-v5 (single and sync-vectorised) and envpool's Ant-v4."""
    rows = []
    rng = np.random.default_rng(0)
    try:
        import gymnasium as gym

        single = gym.make("Ant-v5")
        ant_dt = cast(Any, single.unwrapped).dt
        assert abs(ant_dt - ANT_DT_S) < 1e-12, ant_dt
        single.reset(seed=0)
        assert single.action_space.shape is not None
        single_actions = random_actions(rng, single.action_space.shape, 1024)

        def ant_single() -> float:
            i = 0

            def step() -> None:
                nonlocal i
                _, _, terminated, truncated, _ = single.step(single_actions[i % 1024])
                i += 1
                if terminated or truncated:
                    single.reset()

            steps = batch_steps(args.env_steps, 1)
            return timed(step, steps, max(2, steps // 10), 1)

        rows.append(Contender("Gymnasium Ant-v5", 1, 1, ANT_DT_S, ant_single, "random"))

        vec = gym.make_vec("Ant-v5", num_envs=args.ant_vec_envs, vectorization_mode="sync")
        vec.reset(seed=0)
        assert vec.action_space.shape is not None
        vec_actions = random_actions(rng, vec.action_space.shape, 256)

        def ant_sync() -> float:
            i = 0

            def step() -> None:
                nonlocal i
                vec.step(vec_actions[i % 256])
                i += 1

            steps = batch_steps(args.env_steps, vec.num_envs)
            return timed(step, steps, max(2, steps // 10), vec.num_envs)

        name = f"Gymnasium Ant-v5 sync x{args.ant_vec_envs}"
        rows.append(Contender(name, args.ant_vec_envs, 1, ANT_DT_S, ant_sync, "random"))
    except ImportError as e:
        print(f"note: Gymnasium's MuJoCo envs unavailable ({e}): Ant-v5 rows skipped")
    try:
        import envpool
    except ImportError as e:
        print(f"note: envpool unavailable ({e}): Ant-v4 rows skipped")
        return rows
    n = args.envpool_envs
    for threads in args.threads:
        pool = envpool.make(
            "Ant-v4", env_type="gymnasium", num_envs=n, batch_size=n, num_threads=threads, seed=0
        )
        pool.reset()
        pool_actions = random_actions(rng, (n, *pool.action_space.shape), 256)

        def ant_pool(pool=pool, pool_actions=pool_actions) -> float:
            i = 0

            def step() -> None:
                nonlocal i
                pool.step(pool_actions[i % 256])
                i += 1

            steps = batch_steps(args.env_steps, n)
            return timed(step, steps, max(2, steps // 10), n)

        rows.append(Contender("envpool Ant-v4", n, threads, ANT_DT_S, ant_pool, "random"))
    return rows


# --- memory: one contender per fresh process -------------------------------------------


def rss_mb() -> float:
    """This process's resident set in MB (VmRSS)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def memory_child(kind: str, num_envs: int | str, task: str) -> None:
    """Builds ``num_envs`` environments of ``kind`` and prints RSS before/after as JSON."""
    num_envs = int(num_envs)
    if kind == "ours":
        import hexapod_gym

        config = hexapod_gym.Config(task)
        before = rss_mb()
        core = hexapod_gym.VecCore(config, num_envs, 2, 0)
        zeros = np.zeros((num_envs, hexapod_gym.ACTION_DIM), dtype=np.float32)
        for _ in range(10):
            core.step(zeros)
    elif kind == "ant-sync":
        import gymnasium as gym

        before = rss_mb()
        env = gym.make_vec("Ant-v5", num_envs=num_envs, vectorization_mode="sync")
        env.reset(seed=0)
        for _ in range(10):
            env.step(env.action_space.sample())
    elif kind == "envpool":
        import envpool

        before = rss_mb()
        env = envpool.make(
            "Ant-v4", env_type="gymnasium", num_envs=num_envs, batch_size=num_envs, num_threads=2
        )
        env.reset()
        for _ in range(10):
            env.step(np.zeros((num_envs, *env.action_space.shape), dtype=np.float32))
    else:
        raise ValueError(kind)
    after = rss_mb()
    print(json.dumps({"before_mb": before, "after_mb": after}))


def child_rss(kind: str, num_envs: int, task: str) -> dict[str, float] | None:
    """RSS before/after building ``num_envs`` envs of ``kind`` in a fresh interpreter."""
    child = "from baselines.bench.peers import memory_child; memory_child(*sys.argv[1:])"
    cmd = [sys.executable, "-c", f"import sys; {child}", kind, str(num_envs), task]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=ROOT)
    if done.returncode != 0:
        print(f"note: memory of {kind} x{num_envs} failed: {done.stderr.strip()[-300:]}")
        return None
    return json.loads(done.stdout.strip().splitlines()[-1])


def rust_peak_rss_mb(task: str, num_envs: int) -> float | None:
    """Peak RSS in MB of ``bench_vec`` stepping ``num_envs`` environments (its VmHWM)."""
    if not RUST_BENCH.exists():
        return None
    cmd = [str(RUST_BENCH), task, str(num_envs), "2", "10", "2"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    kb = next(int(line.split()[1]) for line in out.splitlines() if line.startswith("peak_rss_kb"))
    return kb / 1024 if kb else None


def memory_rows(args: Args) -> list[str]:
    """Markdown rows: RSS per environment of each contender, built in a fresh process."""
    rows = []
    big = max(args.num_envs)
    for kind, name, n in (
        ("ours", "HexapodVecEnv's core (`VecCore`)", big),
        ("ours", "HexapodVecEnv's core (`VecCore`)", min(args.num_envs)),
        ("ant-sync", "Gymnasium Ant-v5 sync", args.ant_vec_envs),
        ("envpool", "envpool Ant-v4", args.envpool_envs),
        ("envpool", "envpool Ant-v4", big),
    ):
        rss = child_rss(kind, n, args.task)
        if rss is not None:
            delta = rss["after_mb"] - rss["before_mb"]
            rows.append(
                f"| {name} | {n} | {rss['before_mb']:.0f} | {rss['after_mb']:.0f} "
                f"| {delta:.1f} | {1024 * delta / n:.0f} |"
            )
    one, many = rust_peak_rss_mb(args.task, 1), rust_peak_rss_mb(args.task, big)
    if one is not None and many is not None:
        per_env = 1024 * (many - one) / (big - 1)
        rows.append(
            f"| Rust `bench_vec` (peak, no Python) | {big} | {one:.0f} (N = 1) | {many:.0f} "
            f"| {many - one:.1f} | {per_env:.0f} |"
        )
    return rows


# --- the report ---------------------------------------------------------------------------


def machine() -> str:
    """One line: CPU model, cores, load average, Python, numpy and the peers' versions."""
    model = platform.processor() or "?"
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            model = line.split(":", 1)[1].strip()
            break
    versions = []
    for module in ("hexapod_gym", "numpy", "gymnasium", "mujoco", "envpool"):
        try:
            versions.append(f"{module} {__import__(module).__version__}")
        except ImportError:
            versions.append(f"{module} absent")
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    return f"{model}, {os.cpu_count()} CPUs, load average {load}; " + ", ".join(versions)


def table(rows: list[Contender]) -> list[str]:
    lines = [
        "| contender | actions | N | threads | env-steps/s (median) | min - max "
        "| us per env-step | control dt / s | real-time factor |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.name} | {r.actions} | {r.num_envs} | {r.threads} | {r.median:,.0f} "
            f"| {min(r.samples):,.0f} - {max(r.samples):,.0f} | {1e6 / r.median:.1f} "
            f"| {r.dt_s:g} | {r.median * r.dt_s:,.0f} |"
        )
    return lines


def find(rows: list[Contender], name: str, n: int, threads: int) -> Contender | None:
    return next(
        (r for r in rows if r.name == name and r.num_envs == n and r.threads == threads), None
    )


def criteria(rows: list[Contender], args: Args) -> list[str]:
    """The issue's checks, each with its numbers (skipped where a row is missing)."""
    out = []
    core = "Rust VecEnv" if RUST_BENCH.exists() else "HexapodVecEnv (Python)"
    pool = find(rows, "envpool Ant-v4", args.envpool_envs, 2)
    for name in (core, "HexapodVecEnv (Python)"):
        mine = find(rows, name, 64, 2)
        if mine and pool:
            ratio = mine.median * mine.dt_s / (pool.median * pool.dt_s)
            out.append(
                f"- RTF, {name} N = 64 on 2 threads / envpool Ant-v4 x{args.envpool_envs} on 2: "
                f"{mine.median * mine.dt_s:,.0f} / {pool.median * pool.dt_s:,.0f} = "
                f"**{ratio:.2f}x** (target >= 2)"
            )
    rust, python = find(rows, "Rust VecEnv", 64, 2), find(rows, "HexapodVecEnv (Python)", 64, 2)
    if rust and python:
        gap = (rust.median / python.median - 1) * 100
        out.append(
            f"- Python `HexapodVecEnv` vs the Rust core at N = 64, 2 threads: {python.median:,.0f}"
            f" vs {rust.median:,.0f} env-steps/s, {gap:+.1f} % slower (target within 10 %)"
        )
    for name in ("Rust VecEnv", "HexapodVecEnv (Python)"):
        for n in (n for n in args.num_envs if n >= 64):
            one, two = find(rows, name, n, 1), find(rows, name, n, 2)
            if one and two:
                out.append(
                    f"- {name}, N = {n}: 2 threads / 1 thread = {two.median / one.median:.2f}x"
                    " (target >= 1.8)"
                )
        for threads in args.threads:
            costs = {
                n: 1e6 / r.median
                for n in args.num_envs
                if n >= 16 and (r := find(rows, name, n, threads))
            }
            if len(costs) >= 2:
                spread = (max(costs.values()) / min(costs.values()) - 1) * 100
                listed = ", ".join(f"N = {n}: {c:.0f}" for n, c in costs.items())
                out.append(
                    f"- {name}, {threads} thread(s), us per env-step {listed}: spread "
                    f"{spread:.0f} % (target within 15 %)"
                )
    if pool and (one := find(rows, "envpool Ant-v4", args.envpool_envs, 1)):
        out.append(
            f"- (peer) envpool Ant-v4 x{args.envpool_envs}: 2 threads / 1 = "
            f"{pool.median / one.median:.2f}x"
        )
    return out


def ppo_report(args: Args) -> list[str]:
    """The table of ``baselines/bench/ppo.py`` (PPO fps, ours against the null VecEnv)."""
    cmd = [sys.executable, "-m", "baselines.bench.ppo", *shlex.split(args.ppo_args)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=ROOT)
    if done.returncode != 0:
        return [f"`{' '.join(cmd[1:])}` failed: {done.stderr.strip()[-500:]}"]
    return [f"`python {' '.join(cmd[1:])}`:", "", done.stdout.strip()]


@dataclass
class Args:
    """Throughput against the peers: env-steps/s and real-time factor, side by side."""

    task: str = "straight"
    num_envs: tuple[int, ...] = (1, 16, 64, 256)
    """our environments per VecEnv."""
    threads: tuple[int, ...] = (1, 2)
    """rayon threads (envpool's threads alike)."""
    ant_vec_envs: int = 16
    envpool_envs: int = 64
    env_steps: int = 4096
    """env steps per measurement (all envs)."""
    repeats: int = 5
    no_memory: bool = False
    """skip the RSS subprocesses."""
    ppo: bool = False
    """also run baselines.bench.ppo."""
    ppo_args: str = ""
    """the options passed to baselines.bench.ppo, as one string."""
    markdown: Path | None = None
    """also write the report to this file."""
    quick: bool = False
    """a smoke test: tiny sizes, 1 repeat."""


def main(args: Args) -> None:
    if args.quick:
        args.num_envs, args.env_steps, args.repeats = (1, 4), 64, 1
        args.ant_vec_envs, args.envpool_envs = 4, 4

    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    header = machine()
    rows = ours(args) + peers(args)
    for repeat in range(args.repeats):
        for row in rows:
            row.samples.append(row.run())
        print(f"repeat {repeat + 1}/{args.repeats} done", file=sys.stderr)

    report = [
        f"{started}, {args.task} task, {args.repeats} repeats of ~{args.env_steps} env steps"
        " per contender (alternated)",
        "",
        f"Machine: {header}",
        f"At the end: load average {', '.join(f'{x:.2f}' for x in os.getloadavg())}",
        "",
        *table(rows),
        "",
        *criteria(rows, args),
    ]
    if not args.no_memory:
        report += [
            "",
            "| memory (fresh process) | N | RSS before / MB | after / MB | delta / MB "
            "| per env / KB |",
            "|---|---|---|---|---|---|",
            *memory_rows(args),
        ]
    if args.ppo:
        report += ["", *ppo_report(args)]
    text = "\n".join(report)
    print(text)
    if args.markdown:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(text + "\n")


if __name__ == "__main__":
    main(tyro.cli(Args))
