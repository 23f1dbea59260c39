"""Scripted references: gait-modulation actions computed from the observation alone.

They are what feedback without learning can do on a commanded task, the bar a
learned policy is measured against (baselines/diagnose/reward_terms.py), and the
teachers a policy can be cloned from before PPO (baselines/train/pretrain.py). Each
is a function of the raw (unnormalised) observation batch, so a policy that
sees the same observation can represent it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hexapod_gym import ACTION_DIM

GAIT_SPEED_M_S = 0.0475
STEERING_LOOKAHEAD_M = 0.3
#: The turning gait's own rate: Table 2's 90 deg in its 12 s.
TURN_RATE_RAD_S = (np.pi / 2) / 12.0
#: The course rule's lift action while walking: H x 1.67 (42 mm) over 15-25 mm risers.
COURSE_LIFT = 0.67
#: The least time left the turn is paced over, s (the turn's last steps still turn).
COURSE_MIN_TIME_LEFT_S = 0.5
#: The time before a walking phase ends when the course rule lowers its step again, s:
#: the gait's lift follows its action with a 0.5 s lag, and a higher step carried into
#: the turn's first tripod toppled the walk.
COURSE_SETTLE_S = 1.0

Reference = Callable[[np.ndarray, dict[str, slice], int], np.ndarray]


def feed_forward(obs: np.ndarray, slices: dict[str, slice], dim: int) -> np.ndarray:
    """Stride and period actions that walk the gait at the observed command, r x its speed.

    The speed is S / T: stride x r up to its 1.5 bound, then the period x 1.5 / r
    (task.action.modulation's default bounds: an action of -1..0 gives x0.5..1
    for both, 0..1 gives stride x1..1.5).
    """
    r = obs[:, slices["command"]][:, 0] / GAIT_SPEED_M_S
    stride = np.clip(r, 0.5, 1.5)
    period = np.minimum(1.5 / np.maximum(r, 1e-6), 1.0)
    action = np.zeros((len(obs), dim), dtype=np.float32)
    action[:, ACTION_DIM] = (stride - 1.0) / 0.5
    action[:, ACTION_DIM + 2] = (period - 1.0) / 0.5
    return action


def steering(obs: np.ndarray, slices: dict[str, slice], dim: int) -> np.ndarray:
    """:func:`feed_forward` with the turn action steering back to the road.

    It aims at the road 0.3 m ahead: the turn action is the heading error plus
    the bearing of the nearest route point that far ahead (rad, gain 1,
    clipped to the action's bounds; +1 turns left at the default bound).
    """
    action = feed_forward(obs, slices, dim)
    action[:, ACTION_DIM + 3] = steering_action(obs, slices)
    return action


def steering_action(obs: np.ndarray, slices: dict[str, slice]) -> np.ndarray:
    """The turn action that aims at the road :data:`STEERING_LOOKAHEAD_M` ahead."""
    heading_error = obs[:, slices["command"]][:, 1]
    bearing = np.arctan2(obs[:, slices["route_offset"]][:, 1], STEERING_LOOKAHEAD_M)
    return np.clip(heading_error + bearing, -1.0, 1.0)


def course(obs: np.ndarray, slices: dict[str, slice], dim: int) -> np.ndarray:
    """The whole course: :func:`steering` with a quicker clock, a higher step and a paced turn.

    - **Speed by the period first.** The gait's clock runs up to 2 x before the
      stride grows: on the stairs, strides over 1 x land the feet on the step
      noses and the walk falls (on 64 design seeds, 13 falls at stride-first,
      3 at period-first).
    - **Lift x1.67 while walking** (42 mm over 15-25 mm risers), back to x1 in
      a walking phase's last :data:`COURSE_SETTLE_S`; not in the turn, where the
      action also scales the turn's lift and the walk fell.
    - **The turn paced by the time left.** In the turn (command 0) the turn
      action asks for the rate that turns the heading error in the time left in
      the phase: A (1 + k) turns at (1 + k) x the gait's 90 deg per 12 s.
    """
    command = obs[:, slices["command"]]
    r = command[:, 0] / GAIT_SPEED_M_S
    walking = r > 0
    time_left = obs[:, slices["phase_time_left"]][:, 0]
    stepping_high = walking & (time_left >= COURSE_SETTLE_S)
    safe_r = np.maximum(r, 1e-6)
    period = np.clip(1.0 / safe_r, 0.5, 1.0)
    stride = np.clip(r * period, 0.5, 1.5)
    rate = command[:, 1] / np.maximum(time_left, COURSE_MIN_TIME_LEFT_S) / TURN_RATE_RAD_S
    action = np.zeros((len(obs), dim), dtype=np.float32)
    action[:, ACTION_DIM] = np.where(walking, (stride - 1.0) / 0.5, 0.0)
    action[:, ACTION_DIM + 1] = np.where(stepping_high, COURSE_LIFT, 0.0)
    action[:, ACTION_DIM + 2] = np.where(walking, (period - 1.0) / 0.5, 0.0)
    action[:, ACTION_DIM + 3] = np.where(
        walking, steering_action(obs, slices), np.clip((rate - 1.0) / 0.5, -1.0, 1.0)
    )
    return action


REFERENCES: dict[str, Reference] = {
    "feed-forward": feed_forward,
    "steering": steering,
    "course": course,
}
#: The observation groups each reference reads.
NEEDS: dict[str, list[str]] = {
    "feed-forward": ["command"],
    "steering": ["command", "route_offset"],
    "course": ["command", "route_offset", "phase_time_left"],
}


def reference_named(name: str, slices: dict[str, slice], dim: int) -> Reference:
    """The reference called `name`, after checking the task observes and acts what it needs."""
    if name not in REFERENCES:
        raise SystemExit(f"unknown reference {name!r}; known: {', '.join(REFERENCES)}")
    missing = [group for group in NEEDS[name] if group not in slices]
    if missing:
        raise SystemExit(f"reference {name!r} needs the observation group(s) {missing}")
    if dim <= ACTION_DIM + 3:
        raise SystemExit(
            f"reference {name!r} acts on the gait modulation: the task has {dim} actions, "
            "task.action.modulation.enabled gives 22"
        )
    return REFERENCES[name]


class ScriptedPolicy:
    """A reference behind SB3's ``predict``, for evaluate.py: raw observations in, actions out."""

    def __init__(self, name: str, slices: dict[str, slice], dim: int) -> None:
        self.act, self.slices, self.dim = reference_named(name, slices, dim), slices, dim

    def predict(
        self, observation: np.ndarray, deterministic: bool = True
    ) -> tuple[np.ndarray, None]:
        return self.act(np.atleast_2d(observation), self.slices, self.dim), None
