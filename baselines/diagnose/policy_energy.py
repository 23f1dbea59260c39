"""Where a shipped policy's energy goes: its joint residual or its gait modulation.

Plays a shipped policy (``hexapod_gym.policies``) on design episodes, then again with
part of its action replaced: the residual zeroed, the modulation zeroed, each of the
modulation's factors held at the policy's mean, and the gait alone with the policy's
mean modulation held. What a row saves against the policy is what that part spends:

    python -m baselines.diagnose.policy_energy --policy straight_random \\
        --env 'task.command.forward_speed_m_s=[0.0475,0.0475]'

prints one row per variant: success and energy per metre over the episodes, and,
for the policy itself, the modulation's mean, spread and share of steps at a bound.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import tyro

from hexapod_gym import policies
from hexapod_gym._core import ACTION_DIM

MODULATION = ("stride", "lift", "period", "turn")
Actor = Callable[[np.ndarray], np.ndarray]


@dataclass
class Args:
    """Where a shipped policy's energy goes."""

    policy: str = "straight_random"
    episodes: int = 16
    seed: int = 50_000
    """the first seed (the recipes' design set)."""
    env: tyro.conf.UseAppendAction[list[str]] = field(default_factory=list)
    """a task keyword as KEY=JSON, on top of the policy's own."""


def play(policy: policies.Policy, act: Actor, args: Args, overrides: dict) -> tuple:
    """Each episode's success and J/m, and every action taken, under ``act``."""
    env = policy.make_vector_env(args.episodes, **overrides)
    try:
        obs, _ = env.reset(seed=args.seed)
        done = np.zeros(args.episodes, dtype=bool)
        success, energy, distance = (np.zeros(args.episodes) for _ in range(3))
        actions = []
        while not done.all():
            action = act(obs)
            actions.append(action[~done])
            obs, _, terminated, truncated, info = env.step(action)
            ended = ~done & (terminated | truncated)
            success[ended] = info["success"][ended]
            energy[ended] = info["energy"][ended]
            distance[ended] = info["distance"][ended]
            done |= ended
    finally:
        env.close()
    return success, energy / np.maximum(distance, 1e-3), np.concatenate(actions)


def main(args: Args) -> None:
    policy = policies.load(args.policy)
    overrides = {k: json.loads(v) for k, v in (item.split("=", 1) for item in args.env)}
    success, per_m, actions = play(policy, policy, args, overrides)
    modulation = actions[:, ACTION_DIM:]
    if modulation.shape[1] != len(MODULATION):
        raise SystemExit(f"{args.policy} has no gait modulation in its actions")
    mean = modulation.mean(axis=0)
    print(f"| {args.policy} | success {success.mean():.0%} | {per_m.mean():.2f} J/m |")
    for i, name in enumerate(MODULATION):
        at_bound = (np.abs(modulation[:, i]) > 0.95).mean()
        print(
            f"|   {name}: mean {mean[i]:+.3f}, std {modulation[:, i].std():.3f}, "
            f"at a bound {at_bound:.0%} |"
        )

    def replaced(columns: slice | int, value: np.ndarray | float) -> Actor:
        def act(obs: np.ndarray) -> np.ndarray:
            action = policy(obs).copy()
            action[:, columns] = value
            return action

        return act

    def gait_with_mean_modulation(obs: np.ndarray) -> np.ndarray:
        action = np.zeros((len(obs), policy.action_dim), dtype=np.float32)
        action[:, ACTION_DIM:] = mean
        return action

    variants: list[tuple[str, Actor]] = [
        ("the residual zeroed", replaced(slice(0, ACTION_DIM), 0.0)),
        ("the modulation zeroed", replaced(slice(ACTION_DIM, None), 0.0)),
        *(
            (f"{name} held at its mean", replaced(ACTION_DIM + i, mean[i]))
            for i, name in enumerate(MODULATION)
        ),
        ("the gait, the mean modulation held", gait_with_mean_modulation),
        ("the gait (zero action)", lambda obs: np.zeros((len(obs), policy.action_dim), "f4")),
    ]
    for name, act in variants:
        success, per_m, _ = play(policy, act, args, overrides)
        print(f"| {name} | success {success.mean():.0%} | {per_m.mean():.2f} J/m |")


if __name__ == "__main__":
    main(tyro.cli(Args))
