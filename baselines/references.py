"""Scripted references: gait-modulation actions computed from the observation alone.

They are what feedback without learning can do on a commanded task, the bar a
learned policy is measured against (``baselines.diagnose.reward_terms``,
``baselines.evaluate.policy --reference``), and the teachers a policy can be cloned
from before PPO (``baselines/train/pretrain.py``). Each is a function of the raw
(unnormalised) observation batch, so a policy that sees the same observation can
represent it.

What a rule needs of the task it reads from the task's own config
(:class:`GaitModulation`): the analytic gait's speed (S / Ts, 95 mm per 2 s stance:
47.5 mm/s) and gait modulation's bounds (``task.action.modulation``: action 0 is the
paper's gait, -1 and +1 the bounds of each factor, linear on each side of 0).
:func:`reference_named` binds a rule to an environment's config.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any, Literal, Protocol, get_args

import numpy as np

from hexapod_gym import ACTION_DIM, Config

STEERING_LOOKAHEAD_M = 0.3
#: The turning gait's own rate: Table 2's 90 deg in its 12 s.
TURN_RATE_RAD_S = (np.pi / 2) / 12.0
#: The course rule's lift action while walking: H x 1.67 (42 mm) over 15-25 mm risers
#: at the default bound (step height x2 at +1).
COURSE_LIFT = 0.67
#: The least time left the turn is paced over, s (the turn's last steps still turn).
COURSE_MIN_TIME_LEFT_S = 0.5
#: The time before a walking phase ends when the course rule lowers its step again, s:
#: the gait's lift follows its action with a 0.5 s lag, and a higher step carried into
#: the turn's first tripod toppled the walk.
COURSE_SETTLE_S = 1.0

#: A rule bound to a task: the raw observation batch in, the action batch out.
Reference = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class GaitModulation:
    """The task's analytic gait and the bounds of its modulation, from its config."""

    speed_m_s: float
    """the straight gait's body speed: stride length S over stance time Ts."""
    stride: tuple[float, float]
    """bounds of the factor on S (``task.action.modulation.stride_scale``)."""
    step_height: tuple[float, float]
    """bounds of the factor on the lift H (``step_height_scale``)."""
    period: tuple[float, float]
    """bounds of the factor on the period T (``period_scale``)."""
    turn: float
    """the largest turn k (``turn``): the turn action a turns k a."""

    @classmethod
    def of(cls, config: Config) -> GaitModulation:
        """`config`'s gait and modulation bounds."""
        values = config.to_dict()
        gait = values["robot"]["gait"]["straight"]
        bounds = values["task"]["action"]["modulation"]
        return cls(
            speed_m_s=gait["stride_length_m"] / gait["stance_time_s"],
            stride=(bounds["stride_scale"][0], bounds["stride_scale"][1]),
            step_height=(bounds["step_height_scale"][0], bounds["step_height_scale"][1]),
            period=(bounds["period_scale"][0], bounds["period_scale"][1]),
            turn=bounds["turn"],
        )


def action_for(factor: np.ndarray, bounds: tuple[float, float]) -> np.ndarray:
    """The action in [-1, 1] whose factor is `factor`: the core's map inverted (linear
    from the lower bound at -1 to 1 at 0, and from 1 at 0 to the upper bound at +1)."""
    low, high = bounds
    return np.where(factor < 1.0, (factor - 1.0) / (1.0 - low), (factor - 1.0) / (high - 1.0))


def feed_forward(
    obs: np.ndarray, slices: dict[str, slice], dim: int, gait: GaitModulation
) -> np.ndarray:
    """Stride and period actions that walk the gait at the observed command, r x its speed.

    The speed is S / T: stride x r up to its upper bound, then the period x (that
    bound) / r; under the stride's lower bound, the stride's bound.
    """
    r = obs[:, slices["command"]][:, 0] / gait.speed_m_s
    stride = np.clip(r, *gait.stride)
    period = np.minimum(gait.stride[1] / np.maximum(r, 1e-6), 1.0)
    action = np.zeros((len(obs), dim), dtype=np.float32)
    action[:, ACTION_DIM] = action_for(stride, gait.stride)
    action[:, ACTION_DIM + 2] = action_for(period, gait.period)
    return action


def steering(
    obs: np.ndarray, slices: dict[str, slice], dim: int, gait: GaitModulation
) -> np.ndarray:
    """:func:`feed_forward` with the turn action steering back to the road.

    It aims at the road 0.3 m ahead: the turn action is the heading error plus
    the bearing of the nearest route point that far ahead (rad, gain 1,
    clipped to the action's bounds; +1 turns left).
    """
    action = feed_forward(obs, slices, dim, gait)
    action[:, ACTION_DIM + 3] = steering_action(obs, slices)
    return action


def steering_action(obs: np.ndarray, slices: dict[str, slice]) -> np.ndarray:
    """The turn action that aims at the road :data:`STEERING_LOOKAHEAD_M` ahead."""
    heading_error = obs[:, slices["command"]][:, 1]
    bearing = np.arctan2(obs[:, slices["route_offset"]][:, 1], STEERING_LOOKAHEAD_M)
    return np.clip(heading_error + bearing, -1.0, 1.0)


def high_step(
    obs: np.ndarray, slices: dict[str, slice], dim: int, gait: GaitModulation
) -> np.ndarray:
    """The paper's gait with its lift held at x1.67 (:data:`COURSE_LIFT`), nothing else.

    The least a gait needs over a riser taller than its 25 mm lift: the bar, on the
    stairs, for a policy that may modulate the gait (the 28 mm stairs stop the paper's
    gait at the first riser; 42 mm clears them).
    """
    action = np.zeros((len(obs), dim), dtype=np.float32)
    action[:, ACTION_DIM + 1] = COURSE_LIFT
    return action


def course(obs: np.ndarray, slices: dict[str, slice], dim: int, gait: GaitModulation) -> np.ndarray:
    """The whole course: :func:`steering` with a quicker clock, a higher step and a paced turn.

    - **Speed by the period first.** The gait's clock runs up to its bound (2 x at
      the default) before the stride grows: on the stairs, strides over 1 x land the
      feet on the step noses and the walk falls (on 64 design seeds, 13 falls at
      stride-first, 3 at period-first).
    - **Lift x1.67 while walking** (42 mm over 15-25 mm risers), back to x1 in
      a walking phase's last :data:`COURSE_SETTLE_S`; not in the turn, where the
      action also scales the turn's lift and the walk fell.
    - **The turn paced by the time left.** In the turn (command 0) the turn
      action asks for the rate that turns the heading error in the time left in
      the phase: A (1 + k) turns at (1 + k) x the gait's 90 deg per 12 s.
    """
    command = obs[:, slices["command"]]
    r = command[:, 0] / gait.speed_m_s
    walking = r > 0
    time_left = obs[:, slices["phase_time_left"]][:, 0]
    stepping_high = walking & (time_left >= COURSE_SETTLE_S)
    safe_r = np.maximum(r, 1e-6)
    period = np.clip(1.0 / safe_r, gait.period[0], 1.0)
    stride = np.clip(r * period, *gait.stride)
    rate = command[:, 1] / np.maximum(time_left, COURSE_MIN_TIME_LEFT_S) / TURN_RATE_RAD_S
    action = np.zeros((len(obs), dim), dtype=np.float32)
    action[:, ACTION_DIM] = np.where(walking, action_for(stride, gait.stride), 0.0)
    action[:, ACTION_DIM + 1] = np.where(stepping_high, COURSE_LIFT, 0.0)
    action[:, ACTION_DIM + 2] = np.where(walking, action_for(period, gait.period), 0.0)
    action[:, ACTION_DIM + 3] = np.where(
        walking, steering_action(obs, slices), np.clip((rate - 1.0) / gait.turn, -1.0, 1.0)
    )
    return action


#: The references' names (a type, so that command lines can offer them as choices).
ReferenceName = Literal["feed-forward", "steering", "high-step", "course"]
REFERENCES: dict[str, Callable[..., np.ndarray]] = {
    "feed-forward": feed_forward,
    "steering": steering,
    "high-step": high_step,
    "course": course,
}
assert tuple(REFERENCES) == get_args(ReferenceName)
#: The observation groups each reference reads.
NEEDS: dict[str, list[str]] = {
    "feed-forward": ["command"],
    "steering": ["command", "route_offset"],
    "high-step": [],
    "course": ["command", "route_offset", "phase_time_left"],
}


class Face(Protocol):
    """What a reference reads of an environment (any of hexapod_gym's faces)."""

    @property
    def config(self) -> Config: ...

    @property
    def obs_slices(self) -> dict[str, slice]: ...

    @property
    def action_space(self) -> Any: ...


def reference_named(name: str, env: Face) -> Reference:
    """The reference called `name` bound to `env`'s task, after checking that the task
    observes and acts what it needs."""
    if name not in REFERENCES:
        raise SystemExit(f"unknown reference {name!r}; known: {', '.join(REFERENCES)}")
    slices, dim = env.obs_slices, int(env.action_space.shape[-1])
    missing = [group for group in NEEDS[name] if group not in slices]
    if missing:
        raise SystemExit(f"reference {name!r} needs the observation group(s) {missing}")
    if dim <= ACTION_DIM + 3:
        raise SystemExit(
            f"reference {name!r} acts on the gait modulation: the task has {dim} actions, "
            "task.action.modulation.enabled gives 22"
        )
    rule = REFERENCES[name]
    return partial(rule, slices=slices, dim=dim, gait=GaitModulation.of(env.config))


class ScriptedPolicy:
    """A reference behind SB3's ``predict``: raw observations in, actions out."""

    def __init__(self, name: str, env: Face) -> None:
        self.act = reference_named(name, env)

    def predict(
        self, observation: np.ndarray, deterministic: bool = True
    ) -> tuple[np.ndarray, None]:
        return self.act(np.atleast_2d(observation)), None
