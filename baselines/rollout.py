"""The rollout every job uses: each environment's first episode, side by side, and its statistics.

:func:`first_episodes` steps a :class:`~hexapod_gym.sb3.HexapodVecEnv` of N
environments (environment ``i`` seeded ``seed + i``, so episode ``i`` is the one a
single environment on that seed gives) until every environment's first episode has
ended, and returns one :class:`Episode` per environment. The policy is anything with
SB3's ``predict`` (an SB3 PPO, a scripted rule, a noise source, a torch agent behind
an adapter), or None for the analytic gait (a zero action); it sees the raw
observations, or them normalised by ``norm`` (SB3's ``VecNormalize`` statistics).
Rewards are the task's own, raw and undiscounted. The steps after an environment's
first episode (the next episode, already started by the core) are not counted.

Counted per episode: the return and each reward term's sum; at its end, distance,
route deviation, heading, position, success, energy and the speed command and its
error, and whether the task ended it (``ended_early``: a fall, body contact, or the
stairs' success hold) or its time limit did; per step, the joint speeds (from the
raw observation's ``joint_velocities``, the ended episode's last step included) and
the feet on the ground (the observation's ``foot_contacts``: the core's own
threshold on each foot's normal force). :func:`summarise` and :func:`headline`
reduce a list of episodes to the figures the reports print.

Where a job needs more of each step (the actions, a trace of one environment), it
passes ``on_step``, which sees every :class:`Step`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Protocol, cast

import numpy as np

from hexapod_gym import Config
from hexapod_gym.sb3 import HexapodVecEnv


class Predictor(Protocol):
    """What a policy offers: SB3's ``predict`` (an SB3 PPO, or an adapter)."""

    def predict(self, observation: Any, *, deterministic: bool = ...) -> tuple[Any, Any]: ...


class Normaliser(Protocol):
    """Observation statistics a policy was trained with (SB3's ``VecNormalize``)."""

    def normalize_obs(self, obs: Any) -> Any: ...


@dataclass
class Episode:
    """What one episode achieved."""

    ret: float
    distance_m: float
    deviation_m: float  # the distance from the route at the end
    final_yaw_deg: float  # the heading at the end, unwrapped (a full turn reads 360)
    success: bool
    ended_early: bool  # terminated: a fall, body contact, or the stairs' success hold
    energy_j: float
    steps: int
    max_joint_speed_rad_s: float  # the largest |joint velocity|, all joints and steps
    p99_joint_speed_rad_s: float  # its 99th percentile over all joints and steps
    few_feet_steps: int  # steps with fewer than 3 feet on the ground
    no_feet_steps: int  # steps with no foot on the ground
    at_cap_share: float  # share of joint-steps at the gearbox's speed cap (within 1 %)
    command_speed_m_s: float  # the episode's commanded speed (0: no command)
    speed_error: float  # RMS of (speed - command) / command over the episode (0: no command)
    final_x_m: float  # the body centre at the end, world frame
    final_y_m: float
    reward_terms: dict[str, float] = field(default_factory=dict)  # each term's sum, weighted

    @property
    def fell(self) -> bool:
        """Ended early without reaching the goal: a fall or body contact on the way."""
        return self.ended_early and not self.success

    @property
    def energy_per_m_j(self) -> float:
        """Energy per metre of distance along the route (J/m; the distance floored at 1 mm)."""
        return self.energy_j / max(abs(self.distance_m), 1e-3)

    @property
    def few_feet_share(self) -> float:
        """Share of steps with fewer than 3 feet on the ground."""
        return self.few_feet_steps / self.steps

    @property
    def no_feet_share(self) -> float:
        """Share of steps with no foot on the ground."""
        return self.no_feet_steps / self.steps

    def record(self) -> dict[str, Any]:
        """The episode as a JSON-ready dict, its derived figures included."""
        derived = ("energy_per_m_j", "few_feet_share", "no_feet_share")
        return asdict(self) | {name: getattr(self, name) for name in derived}


@dataclass
class Step:
    """One batch step, as ``on_step`` sees it."""

    action: np.ndarray  # [N, actions]: what the policy asked
    reward: np.ndarray  # [N]: raw
    done: np.ndarray  # [N]: an episode ended (terminated or truncated)
    infos: list[dict[str, Any]]  # SB3's, one per environment
    last_obs: np.ndarray  # [N, obs]: after the step; where an episode ended, its last
    live: np.ndarray  # [N]: the environment's first episode took this step


def time_limited(info: dict[str, Any]) -> bool:
    """The episode that ended at this step's `info` was cut (its time limit, a physics
    fault), not ended by the task: SB3's ``TimeLimit.truncated``."""
    return bool(info.get("TimeLimit.truncated", False))


def speed_cap(config: Config) -> float:
    """The gearbox's cap on a joint's speed, rad/s: the no-load speed x (1 + overspeed margin)."""
    servo = config.to_dict()["robot"]["servo"]
    return float(servo["speed_limit_rad_s"] * (1.0 + servo["overspeed_margin"]))


def make_env(
    task: str,
    num_envs: int,
    seed: int,
    overrides: dict[str, Any] | None = None,
    num_threads: int = 0,
    render: bool = False,
) -> HexapodVecEnv:
    """``num_envs`` environments of `task` with `overrides`, environment ``i`` seeded
    ``seed + i`` (``num_threads`` 0: one per core)."""
    env = HexapodVecEnv(
        num_envs=num_envs,
        task=task,
        seed=seed,
        num_threads=num_threads,
        render_mode="rgb_array" if render else None,
        **(overrides or {}),
    )
    env.seed(seed)
    return env


class _Tracker:
    """The first episode of each of N environments, step by step, until it ends."""

    def __init__(self, env: HexapodVecEnv) -> None:
        n = env.num_envs
        self.joints = env.obs_slices["joint_velocities"]
        self.feet = env.obs_slices["foot_contacts"]
        # A Python float: numpy compares it with the float32 speeds in float32.
        self.at_cap = 0.99 * speed_cap(env.config)
        self.live = np.ones(n, dtype=bool)
        self.ret = np.zeros(n)
        self.steps = np.zeros(n, dtype=int)
        self.few_feet = np.zeros(n, dtype=int)
        self.no_feet = np.zeros(n, dtype=int)
        self.terms: dict[str, np.ndarray] = {}
        self.speeds: list[np.ndarray] = []  # per step, |joint velocity| [N, 18]
        self.episodes: list[Episode | None] = [None] * n

    def record(self, step: Step) -> None:
        live = step.live
        self.ret += np.where(live, step.reward, 0.0)
        self.steps += live
        feet = np.count_nonzero(step.last_obs[:, self.feet] > 0.5, axis=1)
        self.few_feet += live & (feet < 3)
        self.no_feet += live & (feet == 0)
        self.speeds.append(np.abs(step.last_obs[:, self.joints]))
        for key in step.infos[0]:
            if key.startswith("reward_"):
                values = np.array([info[key] for info in step.infos])
                total = self.terms.setdefault(key.removeprefix("reward_"), np.zeros(len(live)))
                total += np.where(live, values, 0.0)
        for i in np.flatnonzero(step.done & live):
            self.episodes[i] = self.episode(int(i), step.infos[i])
        self.live = live & ~step.done

    def episode(self, i: int, info: dict[str, Any]) -> Episode:
        """Environment `i`'s first episode, which ended with `info`."""
        speeds = np.array([s[i] for s in self.speeds[: self.steps[i]]])
        return Episode(
            ret=float(self.ret[i]),
            distance_m=float(info["distance"]),
            deviation_m=float(info["deviation"]),
            final_yaw_deg=float(np.degrees(info["yaw"])),
            success=bool(info["success"]),
            ended_early=not time_limited(info),
            energy_j=float(info["energy"]),
            steps=int(self.steps[i]),
            max_joint_speed_rad_s=float(np.max(speeds)),
            p99_joint_speed_rad_s=float(np.percentile(speeds, 99)),
            few_feet_steps=int(self.few_feet[i]),
            no_feet_steps=int(self.no_feet[i]),
            at_cap_share=float(np.mean(np.greater_equal(speeds, self.at_cap))),
            command_speed_m_s=float(info["command_speed"]),
            speed_error=float(info["speed_error"]),
            final_x_m=float(info["x_position"]),
            final_y_m=float(info["y_position"]),
            reward_terms={key: float(total[i]) for key, total in self.terms.items()},
        )


def first_episodes(
    env: HexapodVecEnv,
    policy: Predictor | None = None,
    seed: int | None = None,
    norm: Normaliser | None = None,
    video: Path | None = None,
    on_step: Callable[[Step], None] | None = None,
) -> list[Episode]:
    """Every environment's first episode from a reset (with `seed`, if given), side by side.

    `policy` None is the analytic gait (a zero action); a policy acts
    deterministically on the observations, normalised by `norm` if given. `env` is
    stepped unwrapped, so rewards and observations are raw. With `video`,
    environment 0's episode is written there as an MP4 (`env` must render): its start,
    then a frame after each step but the last (the core has then started the next).
    """
    if seed is not None:
        env.seed(seed)
    obs: np.ndarray = env.reset()
    tracker = _Tracker(env)
    writer = None if video is None else video_writer(video, round(1 / env.dt))
    zeros = np.zeros((env.num_envs, env.config.action_dim), dtype=np.float32)
    while tracker.live.any():
        if writer is not None and tracker.live[0]:
            writer.append_data(env.get_images()[0])
        if policy is None:
            action = zeros
        else:
            seen = obs if norm is None else norm.normalize_obs(obs)
            action, _ = policy.predict(seen, deterministic=True)
        stepped, reward, done, infos = env.step(action)
        obs = cast(np.ndarray, stepped)  # a Box observation: an array
        # Where an episode ended, obs is the next one's first: its own last is in info.
        last = obs
        if done.any():
            last = obs.copy()
            for i in np.flatnonzero(done):
                last[i] = infos[i]["terminal_observation"]
        step = Step(action, reward, done, list(infos), last, tracker.live.copy())
        if on_step is not None:
            on_step(step)
        tracker.record(step)
    if writer is not None:
        writer.close()
    return [e for e in tracker.episodes if e is not None]


#: Per-episode values whose mean and std :func:`summarise` reports as ``<name>_mean``, ``_std``.
SPREAD = (
    "distance_m",
    "deviation_m",
    "final_yaw_deg",
    "energy_per_m_j",
    "max_joint_speed_rad_s",
    "p99_joint_speed_rad_s",
    "few_feet_share",
    "no_feet_share",
    "at_cap_share",
    "speed_error",
    "command_speed_m_s",
)


def summarise(episodes: Sequence[Episode]) -> dict[str, Any]:
    """A policy's statistics over its episodes (``SPREAD`` as mean and std), and the episodes."""
    summary: dict[str, Any] = {
        "episodes": [e.record() for e in episodes],
        "success_rate": float(np.mean([e.success for e in episodes])),
        "return_mean": float(np.mean([e.ret for e in episodes])),
        "return_std": float(np.std([e.ret for e in episodes])),
        "ended_early": sum(e.ended_early for e in episodes),
        "falls": sum(e.fell for e in episodes),
        "max_joint_speed_rad_s": max(e.max_joint_speed_rad_s for e in episodes),
        # Energy per metre of the episodes that succeeded alone: a fall's is of a shorter walk.
        "energy_per_m_j_successful": float(
            np.mean([e.energy_per_m_j for e in episodes if e.success] or [np.nan])
        ),
    }
    for key in SPREAD:
        values = [getattr(e, key) for e in episodes]
        summary |= {f"{key}_mean": float(np.mean(values)), f"{key}_std": float(np.std(values))}
    return summary


def headline(episodes: Sequence[Episode]) -> dict[str, float]:
    """The periodic evaluation's figures (train.json's ``history``): mean return and its
    std, success rate, mean distance."""
    returns = [e.ret for e in episodes]
    return {
        "return": float(np.mean(returns)),
        "return_std": float(np.std(returns)),
        "success_rate": float(np.mean([e.success for e in episodes])),
        "distance_m": float(np.mean([e.distance_m for e in episodes])),
    }


def pooled_share(episodes: Sequence[Episode], steps_of: Callable[[Episode], int]) -> float:
    """The share of all the episodes' steps that `steps_of` counts."""
    return sum(steps_of(e) for e in episodes) / sum(e.steps for e in episodes)


def video_writer(path: Path, fps: int) -> Any:
    """An imageio MP4 writer (H.264, through the ffmpeg binary imageio-ffmpeg ships)."""
    try:
        import imageio.v2 as imageio
    except ImportError as e:
        raise SystemExit(
            "--video needs imageio and imageio-ffmpeg: pip install 'hexapod_gym[video]'"
        ) from e
    return imageio.get_writer(
        path, fps=fps, codec="libx264", quality=7, macro_block_size=16, ffmpeg_log_level="error"
    )
