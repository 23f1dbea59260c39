"""Where a policy's return comes from: each reward term, the modulation it asks for, per command.

A return alone hides what a policy does. This runs the analytic gait and
periodic checkpoints of a training run side by side on the same held-out
episodes (deterministic actions, the training config's [env]) and prints for
each: the mean episode sum of every weighted reward term, the distance from the
road, |yaw|, energy and speed error at the end, the mean and spread of the
actions after the 18 joints' (gait modulation's stride, step_height, period,
turn), and each episode's speed error beside its command:

    python -m baselines.diagnose.reward_terms --config configs/train/straight_random_clone.toml \\
        runs/sr_s0/checkpoints/ppo_499968_steps.zip

Each checkpoint is read with the VecNormalize statistics saved beside it.
`--feed-forward` adds a scripted reference: stride and period set from the
observed command alone (no feedback), the speed a policy could learn first.
`--steering` adds the same with a proportional steering rule on the turn
action, read from the route offset and the heading error: what feedback alone
can do against the task's slopes and pushes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tyro
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from baselines.config import checkpoint_of, load, vecnormalize_beside
from baselines.references import GaitModulation, ScriptedPolicy
from baselines.rollout import Episode, Predictor, Step, first_episodes, make_env
from hexapod_gym import ACTION_DIM

SCRIPTED = ("feed-forward", "steering")


@dataclass
class Args:
    """Where a policy's return comes from: each reward term, the modulation it asks for."""

    config: Path
    """the training recipe (configs/train/*.toml): its task and its training episodes ([env])."""
    models: tyro.conf.Positional[list[Path]] = field(default_factory=list)
    """SB3 PPO .zip checkpoints, or runs' folders (their best_model.zip); each with the
    VecNormalize statistics saved beside it."""
    episodes: int = 16
    seed: int = 10_000
    """the first held-out seed."""
    feed_forward: bool = False
    """the feed-forward reference too: stride and period from the command alone."""
    steering: bool = False
    """the steering reference too: feed-forward with a steering rule on the turn."""


def run(
    model: Path | str | None, task: str, overrides: dict[str, Any], episodes: int, seed: int
) -> dict[str, Any]:
    """Each environment's first episode under `model`: a checkpoint, None for the
    zero action (the gait), or "feed-forward" / "steering" for the scripted references;
    and the actions of the episodes' steps."""
    env = make_env(task, episodes, seed, overrides)
    policy: Predictor | None = None
    norm = None
    if isinstance(model, Path):
        policy = PPO.load(model, device="cpu")
        norm = VecNormalize.load(str(vecnormalize_beside(model)), env)
    elif model is not None:
        policy = ScriptedPolicy(model, env)
    actions: list[np.ndarray] = []

    def keep_actions(step: Step) -> None:
        actions.append(step.action[step.live])

    ended = first_episodes(env, policy, norm=norm, on_step=keep_actions)
    speed = GaitModulation.of(env.config).speed_m_s
    env.close()
    return {"episodes": ended, "actions": np.concatenate(actions), "gait_speed_m_s": speed}


def report(name: str, run: dict[str, Any]) -> None:
    episodes: list[Episode] = run["episodes"]
    actions = run["actions"]
    terms = {k: np.array([e.reward_terms[k] for e in episodes]) for k in episodes[0].reward_terms}
    last = {
        "success": np.array([e.success for e in episodes]),
        "deviation": np.array([e.deviation_m for e in episodes]),
        "yaw_deg": np.array([e.final_yaw_deg for e in episodes]),
        "energy": np.array([e.energy_j for e in episodes]),
        "speed_error": np.array([e.speed_error for e in episodes]),
        "command_speed": np.array([e.command_speed_m_s for e in episodes]),
    }
    total = sum(v.mean() for v in terms.values())
    paid = ", ".join(f"{k} {v.mean():.2f}" for k, v in terms.items() if abs(v.mean()) >= 0.005)
    print(f"{name}\n  return {total:.2f}: {paid}")
    print(
        f"  at the end: success {last['success'].mean():.0%}, "
        f"{last['deviation'].mean():.3f} m off the road, "
        f"|yaw| {np.abs(last['yaw_deg']).mean():.1f} deg, "
        f"{last['energy'].mean():.1f} J, speed error {last['speed_error'].mean():.3f}"
    )
    if actions.shape[1] > ACTION_DIM:
        extra = actions[:, ACTION_DIM:]
        mean, std = np.round(extra.mean(0), 3), np.round(extra.std(0), 3)
        print(f"  modulation actions: mean {mean}, std {std}")
    print(f"  joint actions: mean |a| {np.abs(actions[:, :ACTION_DIM]).mean():.3f}")
    if last["command_speed"].any():
        order = np.argsort(last["command_speed"])
        pairs = " ".join(
            f"{last['command_speed'][i] / run['gait_speed_m_s']:.2f}x:{last['speed_error'][i]:.2f}"
            for i in order
        )
        print(f"  command (x the gait's speed):speed error  {pairs}")


def main(args: Args) -> None:
    recipe = load(args.config)
    task, overrides = recipe.task, recipe.training_env()
    wanted = {"feed-forward": args.feed_forward, "steering": args.steering}
    scripted = [name for name in SCRIPTED if wanted[name]]
    for model in [None, *scripted, *map(checkpoint_of, args.models)]:
        report(
            "analytic gait" if model is None else str(model),
            run(model, task, overrides, args.episodes, args.seed),
        )


if __name__ == "__main__":
    main(tyro.cli(Args))
