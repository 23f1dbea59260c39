"""Compare a trained residual policy with the analytic gait on held-out seeds.

For one task, runs the paper's analytic gait (zero residual) and, with
``--model``, a Stable-Baselines3 policy (with its ``VecNormalize`` statistics,
if given; repeat both for several policies, such as one per training seed) for
``--episodes`` episodes on seeds ``--seed``, ``--seed + 1``, ... (side by side
in one vector env: episode ``k`` is the one a single environment on seed
``--seed + k`` gives).
Writes ``runs/<name>/evaluate.md`` (per policy, mean and spread over the
episodes of: return, distance, final heading, energy per metre, the fastest
joint and the 99th percentile of joint speed, the shares of steps with fewer
than 3 feet and with no foot on the ground; success rate, episodes ended
early by a fall, body contact or (stairs) 1 s held on the top, falls: ended
early without success), ``evaluate.json`` (the physics step and, per policy,
those statistics and every episode; with several models, ``over_models``: their
success rates and mean returns, mean, spread, worst and each), ``evaluate.png``
(a bar chart) and, with ``--video``, one MP4 per policy of its first episode.

Joint speeds are read from the raw (unnormalised) observation's
``joint_velocities`` group, the ended episode's last step included; a foot is
on the ground when its ``info["foot_forces"]`` exceeds 0.1 N, the threshold of
the foot-contact observation.

Usage::

    python -m baselines.evaluate.policy --task straight                      # analytic gait only
    python -m baselines.evaluate.policy --task stairs --model runs/x/model.zip \\
        --vecnormalize runs/x/vecnormalize.pkl --video
    python -m baselines.evaluate.policy --config configs/train/stairs_hard.toml \\
        --model runs/stairs_hard/model.zip --vecnormalize runs/stairs_hard/vecnormalize.pkl
    python -m baselines.evaluate.policy --config configs/train/straight.toml \\
        --model runs/s0/best_model.zip --vecnormalize runs/s0/best_vecnormalize.pkl \\
        --model runs/s1/best_model.zip --vecnormalize runs/s1/best_vecnormalize.pkl
    python -m baselines.evaluate.policy --config configs/train/straight_random_clone.toml \\
        --reference steering          # a scripted rule (baselines/references.py) beside the gait

``--config`` evaluates on the task and the ``[env]`` overrides of a training
config (baselines/train/ppo.py), i.e. on the episodes the policy was trained for,
with its ``[eval.env]`` on top (the judged episodes of a curriculum).
``--physics-dt`` and ``--substeps`` evaluate it with another physics step or more
solver iterations (rapier's ``num_solver_iterations``) than it was trained with, at
the same control period: ``action_repeat`` is rescaled so that ``action_repeat x
dt`` stays the task's control period, and episodes keep their length in steps::

    python -m baselines.evaluate.policy --config configs/train/straight.toml --physics-dt 0.005 \\
        --model runs/train/best_model.zip --vecnormalize runs/train/best_vecnormalize.pkl
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless: no display needed
import matplotlib.pyplot as plt
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from baselines.config import TrainArgs, load
from baselines.references import REFERENCES, ScriptedPolicy
from baselines.rollout import Episode, Predictor, first_episodes, make_env, summarise
from hexapod_gym import Config
from hexapod_gym.sb3 import HexapodVecEnv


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


def evaluate(
    name: str,
    args: argparse.Namespace,
    out: Path,
    policy: Predictor | None = None,
    vecnormalize: Path | None = None,
) -> list[Episode]:
    """``args.episodes`` held-out episodes of ``policy`` (None: the analytic gait).

    The episodes run side by side in one vector env (environment ``k`` on seed
    ``args.seed + k``, the episode a one-environment run on that seed gives). An
    SB3 policy sees observations through ``vecnormalize``'s statistics if given;
    any other ``policy`` (train_rllib.py's) normalises them itself. With
    ``args.video``, the first episode is run again alone and filmed.
    """

    def normaliser(env: HexapodVecEnv) -> VecNormalize | None:
        if not isinstance(policy, PPO) or vecnormalize is None:
            return None
        norm = VecNormalize.load(str(vecnormalize), env)  # its statistics only
        norm.training = False
        return norm

    env = make_env(args.task, args.episodes, args.seed, args.overrides)
    episodes = first_episodes(env, policy, norm=normaliser(env))
    env.close()
    if args.video:
        film = make_env(args.task, 1, args.seed, args.overrides, render=True)
        first_episodes(
            film, policy, norm=normaliser(film), video=out / f"{name.replace(' ', '_')}.mp4"
        )
        film.close()
    return episodes


def stat(summary: dict[str, Any], key: str, scale: float = 1.0, unit: str = "") -> str:
    """``summary``'s mean +/- std of ``key``, times ``scale``."""
    mean, std = scale * summary[f"{key}_mean"], scale * summary[f"{key}_std"]
    return f"{mean:.2f}{unit} +/- {std:.2f}{unit}"


def table(summaries: dict[str, dict[str, Any]]) -> str:
    """The report's table: one row per policy, mean +/- std over its episodes; success
    first (what the task asks), then the return (what the reward paid).

    A task with a speed command adds the commanded speed and the speed-tracking
    error (RMS over each episode, as a share of its command).
    """
    commanded = any(s["command_speed_m_s_mean"] > 0 for s in summaries.values())
    extra_head = " Command / (mm/s) | Speed error |" if commanded else ""
    rows = [
        "| Policy | Success | Return | Distance / m | Final yaw / deg | Ended early | Falls "
        "| Energy / (J/m) | Energy, successes / (J/m) | Max joint speed / (rad/s) "
        "| p99 joint speed / (rad/s) | Joint-steps at the cap | Steps < 3 feet down "
        "| Steps no foot down |" + extra_head,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        + ("---|---|" if commanded else ""),
    ]
    for name, s in summaries.items():
        extra = (
            f" {stat(s, 'command_speed_m_s', 1000)} | {stat(s, 'speed_error', 100, ' %')} |"
            if commanded
            else ""
        )
        rows.append(
            f"| {name} | {s['success_rate']:.0%} | {stat(s, 'return')} | {stat(s, 'distance_m')} "
            f"| {stat(s, 'final_yaw_deg')} | {s['ended_early']} | {s['falls']} "
            f"| {stat(s, 'energy_per_m_j')} | {s['energy_per_m_j_successful']:.2f} "
            f"| {stat(s, 'max_joint_speed_rad_s')} (max {s['max_joint_speed_rad_s']:.2f}) "
            f"| {stat(s, 'p99_joint_speed_rad_s')} | {stat(s, 'at_cap_share', 100, ' %')} "
            f"| {stat(s, 'few_feet_share', 100, ' %')} | {stat(s, 'no_feet_share', 100, ' %')} |"
            + extra
        )
    return "\n".join(rows)


def bar_chart(summaries: dict[str, dict[str, Any]], path: Path) -> None:
    fig, (left, right) = plt.subplots(1, 2, figsize=(8, 3.2), dpi=110)
    names = list(summaries)
    means, stds = ([summaries[n][f"return_{k}"] for n in names] for k in ("mean", "std"))
    left.bar(names, means, yerr=stds, capsize=4)
    left.set_ylabel("episode return")
    right.bar(names, [100 * summaries[n]["success_rate"] for n in names])
    right.set_ylabel("success / %")
    right.set_ylim(0, 100)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def env_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` as a keyword and its value: JSON if it parses (numbers, lists), else text."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


def model_names(models: list[Path]) -> list[str]:
    """The policies' names: "residual PPO" alone, or each with its run folder's name."""
    if len(models) == 1:
        return ["residual PPO"]
    names = [f"residual PPO ({m.parent.name})" for m in models]
    if len(set(names)) < len(names):
        names = [f"residual PPO {k} ({m})" for k, m in enumerate(models)]
    return names


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--task", default="straight", help="a task name (hexapod_gym.TASKS) or a .toml task file"
    )
    parser.add_argument("--config", type=Path, default=None, help="configs/train TOML: task, [env]")
    parser.add_argument(
        "--model", type=Path, action="append", default=[],
        help="an SB3 PPO .zip to evaluate; repeat for several (training seeds)",
    )  # fmt: skip
    parser.add_argument(
        "--vecnormalize", type=Path, action="append", default=[],
        help="its VecNormalize .pkl: none, or one per --model, in the same order",
    )  # fmt: skip
    parser.add_argument(
        "--reference", action="append", default=[], choices=sorted(REFERENCES),
        help="a scripted reference to evaluate beside them (baselines/references.py)",
    )  # fmt: skip
    parser.add_argument("--episodes", type=int, default=20, help="held-out episodes per policy")
    parser.add_argument(
        "--seeds", choices=("held_out", "design"), default="held_out",
        help="the config's [seeds] set to draw from: held_out for the final report only, "
        "design for choosing a change",
    )  # fmt: skip
    parser.add_argument(
        "--seed", type=int, default=None, help="first seed (default: the --seeds set's first)"
    )
    parser.add_argument("--name", default="evaluate", help="folder under --runs")
    parser.add_argument("--runs", type=Path, default=Path("runs"), help="where run folders go")
    parser.add_argument("--video", action="store_true", help="MP4 of each policy's first episode")
    parser.add_argument("--duration-s", type=float, default=None, help="cut episodes (tests)")
    parser.add_argument(
        "--physics-dt", type=float, default=None, help="physics step / s, same control period"
    )
    parser.add_argument("--substeps", type=int, default=None, help="rapier solver iterations")
    parser.add_argument(
        "--env", action="append", default=[], metavar="KEY=JSON", type=env_override,
        help="one more task keyword after --config's [env], e.g. reset_noise_scale=0.0",
    )  # fmt: skip
    args = parser.parse_args()
    if args.vecnormalize and len(args.vecnormalize) != len(args.model):
        parser.error(
            f"{len(args.vecnormalize)} --vecnormalize for {len(args.model)} --model: "
            "give one per model, in the same order, or none"
        )
    # The recipe's judged episodes ([env], [eval.env]), then --env: TrainArgs.judged_env.
    recipe = TrainArgs(task=args.task) if args.config is None else load(args.config)
    args.task = recipe.task
    if args.seed is None:
        args.seed = getattr(recipe.seeds, args.seeds)
    overrides = recipe.judged_env(dict(args.env))
    if args.duration_s is not None:
        overrides = {**overrides, "duration_s": args.duration_s}
    args.overrides = physics_overrides(args.task, overrides, args.physics_dt, args.substeps)
    out = args.runs / args.name
    out.mkdir(parents=True, exist_ok=True)
    policies: dict[str, Predictor | None] = {"analytic gait": None}
    for name in args.reference:
        probe = make_env(args.task, 1, args.seed, args.overrides)
        policies[f"{name} rule (scripted)"] = ScriptedPolicy(name, probe)
        probe.close()
    statistics: dict[str, Path] = {}
    for k, (name, model) in enumerate(zip(model_names(args.model), args.model, strict=True)):
        policies[name] = PPO.load(model, device="cpu")
        if args.vecnormalize:
            statistics[name] = args.vecnormalize[k]
    report_against_the_gait(policies, args, out, statistics)


def over_models(
    summaries: dict[str, dict[str, Any]], trained_names: list[str]
) -> dict[str, Any] | None:
    """Mean and spread over the trained policies (training seeds): not the gait, nor a
    scripted reference."""
    trained = {n: s for n, s in summaries.items() if n in trained_names}
    if len(trained) < 2:
        return None
    result: dict[str, Any] = {"policies": len(trained)}
    for key in ("success_rate", "return_mean"):
        values = [s[key] for s in trained.values()]
        result |= {
            f"{key}_mean": float(np.mean(values)),
            f"{key}_std": float(np.std(values)),
            f"{key}_min": float(np.min(values)),
            f"{key}_each": values,
        }
    return result


def is_trained(policy: Predictor | None) -> bool:
    """A trained policy (a training seed's), not the gait nor a scripted reference."""
    return policy is not None and not isinstance(policy, ScriptedPolicy)


def over_models_line(over: dict[str, Any]) -> str:
    """The report's sentence on the spread over training seeds."""
    each = ", ".join(f"{v:.0%}" for v in over["success_rate_each"])
    return (
        f"Over the {over['policies']} trained policies: success "
        f"{over['success_rate_mean']:.1%} +/- {over['success_rate_std']:.1%} (each: {each}; "
        f"worst {over['success_rate_min']:.0%}), return {over['return_mean_mean']:.2f} "
        f"+/- {over['return_mean_std']:.2f} (std of the policies' means)."
    )


def report_against_the_gait(
    policies: dict[str, Predictor | None],
    args: argparse.Namespace,
    out: Path,
    statistics: dict[str, Path] | None = None,
) -> dict[str, dict[str, Any]]:
    """Evaluates each policy on the held-out seeds; writes evaluate.md, .json and .png.

    ``statistics`` names each SB3 policy's VecNormalize file, if it has one.
    """
    statistics = statistics or {}
    physics = physics_of(Config(args.task, args.overrides or None))
    summaries = {
        name: summarise(evaluate(name, args, out, p, statistics.get(name)))
        for name, p in policies.items()
    }
    over = over_models(summaries, [n for n, p in policies.items() if is_trained(p)])
    bar_chart(summaries, out / "evaluate.png")
    report = out / "evaluate.md"
    heading = f"# `{args.task}`: {args.episodes} held-out episodes from seed {args.seed}"
    step = (
        f"Physics step {physics['dt_s']:g} s x {physics['action_repeat']} per "
        f"{physics['control_dt_s']:g} s control step, {physics['substeps']} solver substep(s), "
        f"{physics['max_episode_steps']} steps per episode."
    )
    spread = "" if over is None else f"{over_models_line(over)}\n\n"
    report.write_text(
        f"{heading}\n\n{step}\n\n{table(summaries)}\n\n{spread}![evaluate](evaluate.png)\n"
    )
    summary = {
        "command": " ".join(["python", *sys.argv]),
        "task": args.task,
        "seed": args.seed,
        "physics": physics,
        "policies": summaries,
    }
    if over is not None:
        summary["over_models"] = over
    (out / "evaluate.json").write_text(json.dumps(summary, indent=2))
    print(step)
    print(table(summaries))
    if over is not None:
        print(over_models_line(over))
    print(f"report: {report}")
    return summaries


if __name__ == "__main__":
    main()
