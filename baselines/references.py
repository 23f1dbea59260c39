"""Scripted references: gait-modulation actions computed from the observation alone.

They are what feedback without learning can do on a commanded task, the bar a
learned policy is measured against (baselines/reward_terms.py), and the
teachers a policy can be cloned from before PPO (baselines/pretrain.py). Each
is a function of the raw (unnormalised) observation batch, so a policy that
sees the same observation can represent it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hexapod_gym import ACTION_DIM

GAIT_SPEED_M_S = 0.0475
STEERING_LOOKAHEAD_M = 0.3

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
    heading_error = obs[:, slices["command"]][:, 1]
    left_m = obs[:, slices["route_offset"]][:, 1]
    bearing = np.arctan2(left_m, STEERING_LOOKAHEAD_M)
    action[:, ACTION_DIM + 3] = np.clip(heading_error + bearing, -1.0, 1.0)
    return action


REFERENCES: dict[str, Reference] = {"feed-forward": feed_forward, "steering": steering}


def reference_named(name: str, slices: dict[str, slice], dim: int) -> Reference:
    """The reference called `name`, after checking the task observes and acts what it needs."""
    if name not in REFERENCES:
        raise SystemExit(f"unknown reference {name!r}; known: {', '.join(REFERENCES)}")
    needs = ["command"] + (["route_offset"] if name == "steering" else [])
    missing = [group for group in needs if group not in slices]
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
