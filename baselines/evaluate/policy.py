"""Compare trained policies and scripted rules with the analytic gait on held-out seeds.

For one task, runs the paper's analytic gait (zero residual) and, with ``--model``, a
Stable-Baselines3 policy (a run's folder means its ``best_model.zip``; repeat it for
several, such as one per training seed), with ``--reference``, a scripted rule
(``baselines/references.py``), each for ``--episodes`` episodes on seeds ``--seed``,
``--seed + 1``, ... (side by side in one vector env, by ``baselines.rollout``: episode
``k`` is the one a single environment on seed ``--seed + k`` gives). A model sees its
observations through the ``VecNormalize`` statistics its run saved beside it
(``best_vecnormalize.pkl`` beside ``best_model.zip``, ``vecnormalize.pkl`` beside
``model.zip``, ``ppo_vecnormalize_<steps>_steps.pkl`` beside a checkpoint);
``--vecnormalize`` names them instead, one per ``--model`` in the same order.

Writes ``runs/<name>/evaluate.md`` (per policy, mean and spread over the
episodes of: return, distance, final heading, energy per metre, the fastest
joint and the 99th percentile of joint speed, the shares of steps with fewer
than 3 feet and with no foot on the ground; success rate, episodes ended
early by a fall, body contact or (stairs) 1 s held on the top, falls: ended
early without success), ``evaluate.json`` (the physics step and, per policy,
those statistics and every episode; with several models, ``over_models``: their
success rates and mean returns, mean, spread, worst and each), ``evaluate.png``
(a bar chart) and, with ``--video``, one MP4 per policy of its first episode.
Joint speeds and feet on the ground are ``baselines.rollout``'s.

Usage::

    python -m baselines.evaluate.policy --task straight             # the analytic gait only
    python -m baselines.evaluate.policy --config configs/train/stairs_hard.toml \\
        --model runs/stairs_hard/best_model.zip --video
    python -m baselines.evaluate.policy --config configs/train/straight.toml \\
        --model runs/s0/best_model.zip --model runs/s1/best_model.zip
    python -m baselines.evaluate.policy --config configs/train/straight_random_clone.toml \\
        --reference steering                   # a scripted rule beside the gait

``--config`` evaluates on the task of a training recipe (``configs/train/``) and on
its judged episodes: its ``[env]``, with its ``[eval.env]`` on top (the judged
episodes of a curriculum; ``baselines.config.TrainArgs.judged_env``), then ``--env``.
``--physics-dt`` and ``--substeps`` evaluate it with another physics step or more
solver iterations (rapier's ``num_solver_iterations``) than it was trained with, at
the same control period: ``action_repeat`` is rescaled so that ``action_repeat x
dt`` stays the task's control period, and episodes keep their length in steps::

    python -m baselines.evaluate.policy --config configs/train/straight.toml \\
        --physics-dt 0.005 --model runs/train/best_model.zip
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import matplotlib

matplotlib.use("Agg")  # headless: no display needed
import matplotlib.pyplot as plt
import numpy as np
import tyro
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from baselines.config import (
    TrainArgs,
    checkpoint_of,
    command_line,
    load,
    task_keywords,
    vecnormalize_beside,
)
from baselines.references import ReferenceName, ScriptedPolicy
from baselines.rollout import Episode, Predictor, first_episodes, make_env, summarise
from hexapod_gym import Config
from hexapod_gym.sb3 import HexapodVecEnv


@dataclass
class Args:
    """Compare trained policies and scripted rules with the analytic gait on held-out seeds."""

    task: str = "straight"
    """a task (hexapod_gym.TASKS) or a .toml task file; --config's task wins."""
    config: Path | None = None
    """a training recipe (configs/train/*.toml): its task and its judged episodes."""
    model: tyro.conf.UseAppendAction[list[Path]] = field(default_factory=list)
    """an SB3 PPO .zip to evaluate, or a run's folder (its best_model.zip); repeat for
    several (training seeds)."""
    vecnormalize: tyro.conf.UseAppendAction[list[Path]] = field(default_factory=list)
    """a --model's VecNormalize .pkl, one per --model in the same order (default: the
    statistics its run saved beside it)."""
    reference: tyro.conf.UseAppendAction[list[ReferenceName]] = field(default_factory=list)
    """a scripted rule to evaluate beside them (baselines/references.py)."""
    episodes: int = 20
    """held-out episodes per policy."""
    seeds: Literal["held_out", "design"] = "held_out"
    """the recipe's [seeds] set to draw from: held_out for the final report only, design
    for choosing a change."""
    seed: int | None = None
    """the first seed (default: the --seeds set's first)."""
    name: str = "evaluate"
    """the report's folder under --runs."""
    runs: Path = Path("runs")
    """where run folders go."""
    video: bool = False
    """an MP4 of each policy's first episode."""
    duration_s: float | None = None
    """cut every episode to this many seconds (tests)."""
    physics_dt: float | None = None
    """the physics step, s, at the same control period."""
    substeps: int | None = None
    """rapier's solver iterations."""
    env: tyro.conf.UseAppendAction[list[str]] = field(default_factory=list)
    """one more task keyword as KEY=JSON after the recipe's, e.g. reset_noise_scale=0.0."""


@dataclass
class Judged:
    """The episodes every policy is judged on: `episodes` environments of `task` with
    `overrides`, environment k seeded `seed` + k; `video` films each policy's first."""

    task: str
    overrides: dict[str, Any]
    seed: int
    episodes: int
    video: bool = False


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
    judged: Judged,
    out: Path,
    policy: Predictor | None = None,
    vecnormalize: Path | None = None,
) -> list[Episode]:
    """The judged episodes of ``policy`` (None: the analytic gait), side by side.

    An SB3 policy sees observations through ``vecnormalize``'s statistics if given;
    any other ``policy`` (train.rllib's) normalises them itself. With
    ``judged.video``, the first episode is run again alone and filmed.
    """

    def normaliser(env: HexapodVecEnv) -> VecNormalize | None:
        if not isinstance(policy, PPO) or vecnormalize is None:
            return None
        norm = VecNormalize.load(str(vecnormalize), env)  # its statistics only
        norm.training = False
        return norm

    env = make_env(judged.task, judged.episodes, judged.seed, judged.overrides)
    episodes = first_episodes(env, policy, norm=normaliser(env))
    env.close()
    if judged.video:
        film = make_env(judged.task, 1, judged.seed, judged.overrides, render=True)
        video = out / f"{name.replace(' ', '_')}.mp4"
        first_episodes(film, policy, norm=normaliser(film), video=video)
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


def model_names(models: list[Path]) -> list[str]:
    """The policies' names: "residual PPO" alone, or each with its run folder's name."""
    if len(models) == 1:
        return ["residual PPO"]
    names = [f"residual PPO ({m.parent.name})" for m in models]
    if len(set(names)) < len(names):
        names = [f"residual PPO {k} ({m})" for k, m in enumerate(models)]
    return names


def statistics_of(models: list[Path], given: list[Path]) -> list[Path | None]:
    """Each model's VecNormalize file: `given` (one per model), else the one beside it.

    A model without one (a run that saved none) sees raw observations, which a note
    on stderr says.
    """
    if given:
        if len(given) != len(models):
            raise SystemExit(
                f"{len(given)} --vecnormalize for {len(models)} --model: "
                "give one per model, in the same order, or none (the runs' own)"
            )
        return list(given)
    found: list[Path | None] = []
    for model in models:
        beside = vecnormalize_beside(model)
        if not beside.exists():
            print(f"note: no {beside} beside {model}: it sees raw observations", file=sys.stderr)
        found.append(beside if beside.exists() else None)
    return found


def main(args: Args) -> dict[str, dict[str, Any]]:
    models = [checkpoint_of(model) for model in args.model]
    statistics = statistics_of(models, args.vecnormalize)
    recipe = TrainArgs(task=args.task) if args.config is None else load(args.config)
    overrides = recipe.judged_env(task_keywords(args.env))
    if args.duration_s is not None:
        overrides = {**overrides, "duration_s": args.duration_s}
    judged = Judged(
        task=recipe.task,
        overrides=physics_overrides(recipe.task, overrides, args.physics_dt, args.substeps),
        seed=getattr(recipe.seeds, args.seeds) if args.seed is None else args.seed,
        episodes=args.episodes,
        video=args.video,
    )
    out = args.runs / args.name
    out.mkdir(parents=True, exist_ok=True)
    policies: dict[str, Predictor | None] = {"analytic gait": None}
    for rule in args.reference:
        probe = make_env(judged.task, 1, judged.seed, judged.overrides)
        policies[f"{rule} rule (scripted)"] = ScriptedPolicy(rule, probe)
        probe.close()
    by_name: dict[str, Path] = {}
    for name, model, stats in zip(model_names(models), models, statistics, strict=True):
        policies[name] = PPO.load(model, device="cpu")
        if stats is not None:
            by_name[name] = stats
    return report_against_the_gait(policies, judged, out, by_name)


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
    judged: Judged,
    out: Path,
    statistics: dict[str, Path] | None = None,
) -> dict[str, dict[str, Any]]:
    """Evaluates each policy on the judged episodes; writes evaluate.md, .json and .png.

    ``statistics`` names each SB3 policy's VecNormalize file, if it has one.
    """
    statistics = statistics or {}
    physics = physics_of(Config(judged.task, judged.overrides or None))
    summaries = {
        name: summarise(evaluate(name, judged, out, p, statistics.get(name)))
        for name, p in policies.items()
    }
    over = over_models(summaries, [n for n, p in policies.items() if is_trained(p)])
    bar_chart(summaries, out / "evaluate.png")
    report = out / "evaluate.md"
    heading = f"# `{judged.task}`: {judged.episodes} held-out episodes from seed {judged.seed}"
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
        "command": command_line(),
        "task": judged.task,
        "seed": judged.seed,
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
    main(tyro.cli(Args))
