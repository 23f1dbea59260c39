"""What zero-mean action noise alone does to the analytic gait: energy, drift, speed error.

A Gaussian policy starts as the zero action plus its exploration noise. This
measures that starting point on held-out episodes, with the noise on every
action, on the 18 joint actions only, on gait modulation's 4 only, or on one
of those (``stride``, ``lift``, ``period``, ``turn``):

    python -m baselines.diagnose.action_noise --task straight_random --std 0.37 0.135 \\
        --env task.action.residual_scale_rad=0.1

prints one row per (noise, actions) pair: mean energy in J, distance from the
road and |yaw| at the end, and the speed-tracking error (RMS, a share of the
command; 0 without a command).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, get_args

import numpy as np
import tyro

from baselines.config import task_keywords
from baselines.rollout import first_episodes, make_env
from hexapod_gym._core import ACTION_DIM

# The modulation's actions, in order after the 18 joints' (HexapodEnv's Action Space).
MODULATION = ("stride", "lift", "period", "turn")
Group = Literal["all", "joints", "modulation", "stride", "lift", "period", "turn"]
GROUPS: tuple[Group, ...] = get_args(Group)
assert GROUPS[3:] == MODULATION


@dataclass
class Args:
    """What zero-mean action noise alone does to the analytic gait."""

    task: str = "straight_random"
    std: tuple[float, ...] = (0.37,)
    """the noise's standard deviations, each a row per group."""
    groups: tuple[Group, ...] = GROUPS
    """the actions the noise is on."""
    episodes: int = 16
    seed: int = 10_000
    """the first held-out seed."""
    env: tyro.conf.UseAppendAction[list[str]] = field(default_factory=list)
    """a task keyword as KEY=JSON (as baselines.evaluate.policy takes it)."""


def noisy(group: str, dim: int) -> np.ndarray:
    """Which of ``dim`` actions ``group`` puts noise on."""
    if group not in ("all", "joints") and dim <= ACTION_DIM:
        raise SystemExit(f"--groups {group} needs task.action.modulation.enabled: {dim} actions")
    mask = np.zeros(dim, dtype=bool)
    if group in ("all", "joints"):
        mask[: dim if group == "all" else ACTION_DIM] = True
    elif group == "modulation":
        mask[ACTION_DIM:] = True
    else:
        mask[ACTION_DIM + MODULATION.index(group)] = True
    return mask


class Noise:
    """A "policy" of zero-mean Gaussian actions of std `std` on the actions `mask` picks,
    zero on the others, drawn from a generator seeded with `seed`."""

    def __init__(self, std: float, mask: np.ndarray, seed: int) -> None:
        self.std, self.mask, self.rng = std, mask, np.random.default_rng(seed)

    def predict(
        self, observation: np.ndarray, deterministic: bool = True
    ) -> tuple[np.ndarray, None]:
        actions = self.rng.normal(0.0, self.std, (len(observation), len(self.mask)))
        actions = actions.astype(np.float32)
        actions[:, ~self.mask] = 0.0
        return actions, None


def noisy_episodes(
    task: str, std: float, group: str, episodes: int, seed: int, overrides: dict[str, Any]
) -> dict[str, float]:
    """One episode per environment under N(0, std) actions on ``group``; the means at the end."""
    env = make_env(task, episodes, seed, overrides)
    noise = Noise(std, noisy(group, env.config.action_dim), seed)
    ended = first_episodes(env, noise)
    env.close()
    return {
        "energy_j": float(np.mean([e.energy_j for e in ended])),
        "deviation_m": float(np.mean([e.deviation_m for e in ended])),
        "abs_yaw_deg": float(np.mean([abs(e.final_yaw_deg) for e in ended])),
        "speed_error": float(np.mean([e.speed_error for e in ended])),
    }


def main(args: Args) -> None:
    overrides = task_keywords(args.env)
    print(
        "| Noise (std) on | Energy / J | Deviation at the end / m | abs(yaw) / deg | Speed error |"
    )
    print("|---|---|---|---|---|")
    gait = noisy_episodes(args.task, 0.0, "all", args.episodes, args.seed, overrides)
    rows = [("nothing (the gait)", gait)]
    for std in args.std:
        for group in args.groups:
            result = noisy_episodes(args.task, std, group, args.episodes, args.seed, overrides)
            rows.append((f"{group}, {std}", result))
    for name, r in rows:
        print(
            f"| {name} | {r['energy_j']:.1f} | {r['deviation_m']:.3f} "
            f"| {r['abs_yaw_deg']:.1f} | {r['speed_error']:.2f} |"
        )


if __name__ == "__main__":
    main(tyro.cli(Args))
