"""Compare a trained residual policy with the analytic gait on held-out seeds.

For one task, runs the paper's analytic gait (zero residual) and, with
``--model``, a Stable-Baselines3 policy (with its ``VecNormalize`` statistics,
if given) for ``--episodes`` episodes on seeds ``--seed``, ``--seed + 1``, ...
Writes ``runs/<name>/evaluate.md`` (mean and spread of return, distance or yaw
reached, success rate, episodes ended early by a fall, body contact or walking
off the far end of the stairs' top, falls (ended early without success),
energy per metre), ``evaluate.json`` (the physics step and every episode),
``evaluate.png`` (a bar chart) and, with ``--video``, one MP4 per policy of its
first episode.

Usage::

    python baselines/evaluate.py --task straight                      # analytic gait only
    python baselines/evaluate.py --task stairs --model runs/x/model.zip \\
        --vecnormalize runs/x/vecnormalize.pkl --video
    python baselines/evaluate.py --config configs/train/stairs_hard.toml \\
        --model runs/stairs_hard/model.zip --vecnormalize runs/stairs_hard/vecnormalize.pkl

``--config`` evaluates on the task and the ``[env]`` overrides of a training
config (baselines/train_ppo.py), i.e. on the episodes the policy was trained for.
``--physics-dt`` and ``--substeps`` evaluate it with another physics step or more
solver iterations (rapier's ``num_solver_iterations``) than it was trained with, at
the same control period: ``action_repeat`` is rescaled so that ``action_repeat x
dt`` stays the task's control period, and episodes keep their length in steps::

    python baselines/evaluate.py --config configs/train/straight.toml --physics-dt 0.005 \\
        --model runs/train/best_model.zip --vecnormalize runs/train/best_vecnormalize.pkl
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless: no display needed
import matplotlib.pyplot as plt
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from eval_gait import video_writer
from hexapod_gym import Config
from hexapod_gym.sb3 import HexapodVecEnv
from train_ppo import load_config


@dataclass
class Episode:
    """What one episode achieved."""

    ret: float
    distance_m: float
    yaw_rad: float
    success: bool
    ended_early: bool  # terminated: a fall, body contact, or off the far end of the top
    energy_j: float
    steps: int

    @property
    def fell(self) -> bool:
        """Ended early without reaching the goal: a fall or body contact on the way."""
        return self.ended_early and not self.success


def physics_overrides(
    task: str, overrides: dict[str, Any], dt_s: float | None, substeps: int | None
) -> dict[str, Any]:
    """`overrides` with the physics step `dt_s` at the same control period, and `substeps`."""
    overrides = dict(overrides)
    if dt_s is not None:
        period = Config(task, overrides or None).dt  # action_repeat x the trained physics dt
        repeat = round(period / dt_s)
        if repeat < 1 or abs(repeat * dt_s - period) > 1e-9 * period:
            raise SystemExit(
                f"--physics-dt {dt_s} does not divide the control period {period} s "
                f"(action_repeat x physics dt): give {period} / n for a whole n"
            )
        overrides |= {"robot.physics.dt_s": dt_s, "task.action_repeat": repeat}
    if substeps is not None:
        overrides["robot.physics.substeps"] = substeps
    return overrides


def physics_of(config: Config) -> dict[str, Any]:
    """The physics step, solver substeps and control period the episodes run with."""
    values = config.to_dict()
    return {
        "dt_s": values["robot"]["physics"]["dt_s"],
        "substeps": values["robot"]["physics"]["substeps"],
        "action_repeat": values["task"]["action_repeat"],
        "control_dt_s": config.dt,
        "max_episode_steps": config.max_episode_steps,
    }


def make_env(task: str, seed: int, render: bool, overrides: dict[str, Any]) -> HexapodVecEnv:
    env = HexapodVecEnv(
        num_envs=1,
        task=task,
        seed=seed,
        render_mode="rgb_array" if render else None,
        **overrides,
    )
    env.seed(seed)
    return env


def run_episode(policy: PPO | None, env: VecEnv, video: Path | None, fps: int) -> Episode:
    """One episode; `policy` None is the analytic gait (zero residual)."""
    obs = env.reset()
    writer = None if video is None else video_writer(video, fps)
    ret, steps = 0.0, 0
    while True:
        if writer is not None:
            writer.append_data(env.get_images()[0])
        if policy is None:
            action = np.zeros((1, *env.action_space.shape), dtype=np.float32)
        else:
            action, _ = policy.predict(obs, deterministic=True)
        obs, reward, done, infos = env.step(action)
        steps += 1
        raw = env.get_original_reward() if isinstance(env, VecNormalize) else reward
        ret += float(raw[0])
        if done[0]:
            info = infos[0]
            if writer is not None:
                writer.close()
            return Episode(
                ret=ret,
                distance_m=float(info["distance"]),
                yaw_rad=float(info["yaw"]),
                success=bool(info["success"]),
                ended_early=not info.get("TimeLimit.truncated", False),
                energy_j=float(info["energy"]),
                steps=steps,
            )


def evaluate(name: str, args: argparse.Namespace, out: Path) -> list[Episode]:
    policy = None if name == "analytic gait" else PPO.load(args.model, device="cpu")
    episodes = []
    for k in range(args.episodes):
        base = make_env(args.task, args.seed + k, args.video and k == 0, args.overrides)
        env: VecEnv = base
        if policy is not None and args.vecnormalize is not None:
            env = VecNormalize.load(str(args.vecnormalize), env)
            env.training, env.norm_reward = False, False
        video = out / f"{name.replace(' ', '_')}.mp4" if args.video and k == 0 else None
        episodes.append(run_episode(policy, env, video, round(1 / base.dt)))
        env.close()
    return episodes


def table(results: dict[str, list[Episode]]) -> str:
    rows = [
        "| Policy | Return | Distance / m | Yaw / deg | Success | Ended early | Falls "
        "| Energy / (J/m) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, eps in results.items():

        def stat(xs: list[float]) -> str:
            return f"{np.mean(xs):.2f} +/- {np.std(xs):.2f}"

        per_metre = [e.energy_j / max(abs(e.distance_m), 1e-3) for e in eps]
        rows.append(
            f"| {name} | {stat([e.ret for e in eps])} | {stat([e.distance_m for e in eps])} "
            f"| {stat([float(np.degrees(e.yaw_rad)) for e in eps])} "
            f"| {np.mean([e.success for e in eps]):.0%} | {sum(e.ended_early for e in eps)} "
            f"| {sum(e.fell for e in eps)} "
            f"| {stat(per_metre)} |"
        )
    return "\n".join(rows)


def bar_chart(results: dict[str, list[Episode]], path: Path) -> None:
    fig, (left, right) = plt.subplots(1, 2, figsize=(8, 3.2), dpi=110)
    names = list(results)
    returns = [[e.ret for e in results[n]] for n in names]
    left.bar(names, [np.mean(r) for r in returns], yerr=[np.std(r) for r in returns], capsize=4)
    left.set_ylabel("episode return")
    right.bar(names, [100 * np.mean([e.success for e in results[n]]) for n in names])
    right.set_ylabel("success / %")
    right.set_ylim(0, 100)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="straight", help="straight, turn, stairs or course")
    parser.add_argument("--config", type=Path, default=None, help="configs/train TOML: task, [env]")
    parser.add_argument("--model", type=Path, default=None, help="an SB3 PPO .zip to evaluate")
    parser.add_argument("--vecnormalize", type=Path, default=None, help="its VecNormalize .pkl")
    parser.add_argument("--episodes", type=int, default=20, help="held-out episodes per policy")
    parser.add_argument("--seed", type=int, default=10_000, help="first held-out seed")
    parser.add_argument("--name", default="evaluate", help="folder under --runs")
    parser.add_argument("--runs", type=Path, default=Path("runs"), help="where run folders go")
    parser.add_argument("--video", action="store_true", help="MP4 of each policy's first episode")
    parser.add_argument("--duration-s", type=float, default=None, help="cut episodes (tests)")
    parser.add_argument(
        "--physics-dt", type=float, default=None, help="physics step / s, same control period"
    )
    parser.add_argument("--substeps", type=int, default=None, help="rapier solver iterations")
    args = parser.parse_args()
    overrides: dict[str, Any] = {}
    if args.config is not None:
        config = load_config(args.config)
        args.task, overrides = config.get("task", args.task), config.get("env", {})
    if args.duration_s is not None:
        overrides = {**overrides, "duration_s": args.duration_s}
    args.overrides = physics_overrides(args.task, overrides, args.physics_dt, args.substeps)
    physics = physics_of(Config(args.task, args.overrides or None))
    out = args.runs / args.name
    out.mkdir(parents=True, exist_ok=True)
    names = ["analytic gait"] + ([] if args.model is None else ["residual PPO"])
    results = {name: evaluate(name, args, out) for name in names}
    bar_chart(results, out / "evaluate.png")
    report = out / "evaluate.md"
    heading = f"# `{args.task}`: {args.episodes} held-out episodes from seed {args.seed}"
    step = (
        f"Physics step {physics['dt_s']:g} s x {physics['action_repeat']} per "
        f"{physics['control_dt_s']:g} s control step, {physics['substeps']} solver substep(s), "
        f"{physics['max_episode_steps']} steps per episode."
    )
    report.write_text(f"{heading}\n\n{step}\n\n{table(results)}\n\n![evaluate](evaluate.png)\n")
    summary = {
        "command": " ".join(["python", *sys.argv]),
        "task": args.task,
        "seed": args.seed,
        "physics": physics,
        "episodes": {name: [asdict(e) for e in eps] for name, eps in results.items()},
    }
    (out / "evaluate.json").write_text(json.dumps(summary, indent=2))
    print(step)
    print(table(results))
    print(f"report: {report}")


if __name__ == "__main__":
    main()
