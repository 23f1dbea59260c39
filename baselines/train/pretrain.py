"""A policy's start before PPO: a clone of a scripted reference (behaviour cloning, DAgger).

PPO from a random policy on ``straight_random`` learned to walk the command
but not to hold the road cheaply (docs/RESULTS.md), where a scripted steering
rule (baselines/references.py) does both from the same observation. So the
policy can start as that rule's clone and let PPO improve on it:

1. round 0 walks the reference itself and records (observation, its action);
2. each later round walks the clone so far and labels the states it reaches
   with the reference's action (DAgger, Ross et al. 2011): the clone learns to
   recover from its own mistakes, not only the teacher's path;
3. every round's walker acts with Gaussian noise on its actions (DART, Laskey
   et al. 2017) while the labels stay the reference's clean ones. Without it
   the observation's ``previous_action`` is the label itself (a command's
   stride holds for the whole episode), and a clone that copies it walks its
   first step's stride for ever (de Haan et al. 2019's causal confusion);
4. after each round the policy's mean action is fitted to every label so far
   (mean squared error, in the action space);
5. the value function is fitted to every round's discounted returns
   (VecNormalize's normalised rewards, as PPO sees them), so that PPO's first
   advantages measure the clone, not a random critic.

The environment steps of the rounds are the reference's and the clone's, not
PPO's; train.json reports them beside PPO's (``pretrain.env_steps``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from baselines.config import PretrainArgs
from baselines.references import Reference, reference_named
from baselines.rollout import time_limited
from hexapod_gym.sb3 import HexapodVecEnv


@dataclass
class Walk:
    """One round's record: raw observations, the reference's labels, rewards and episode ends."""

    obs: np.ndarray  # [steps, envs, obs]
    labels: np.ndarray  # [steps, envs, actions]
    rewards: np.ndarray  # [steps, envs], raw
    terminated: np.ndarray  # [steps, envs]: a fall (no value after it)
    truncated: np.ndarray  # [steps, envs]: the time limit (the walk would go on)
    successes: list[float]


def clone_reference(
    model: PPO, norm: VecNormalize, args: PretrainArgs, seed: int, fit_threads: int = 1
) -> dict[str, Any]:
    """Fits `model`'s policy to the reference on `norm`'s environments; returns what it measured.

    The walks run on the caller's torch threads (beside rayon's); the fits, while
    rayon sleeps, on `fit_threads`.
    """
    reference = reference_named(args.reference or "", cast(HexapodVecEnv, norm.unwrapped))
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    walks: list[Walk] = []
    rounds = []
    for index in range(args.rounds):
        walk = record(model, norm, reference, index == 0, args.steps_per_round, args.noise, rng)
        walks.append(walk)
        loss = fit_actor(model, norm, walks, args, rng, fit_threads)
        walker = "reference" if index == 0 else "clone"
        success = float(np.mean(walk.successes)) if walk.successes else None
        rounds.append(
            {
                "walker": walker,
                "success_rate": success,
                "episodes": len(walk.successes),
                "action_mse": loss,
            }
        )
        judged = "no episode ended" if success is None else f"success {success:.0%}"
        print(
            f"pretrain round {index}: walked the {walker}, {judged} over "
            f"{len(walk.successes)} episodes; the clone's action MSE {loss:.5f}",
            flush=True,
        )
    value_mse = fit_value(model, norm, walks, args, rng, fit_threads)
    print(f"pretrain: value fitted (MSE {value_mse:.4f}), {time.perf_counter() - start:.0f} s")
    return {
        "reference": args.reference,
        "env_steps": args.rounds * args.steps_per_round * norm.num_envs,
        "rounds": rounds,
        "value_mse": value_mse,
        "wall_s": time.perf_counter() - start,
    }


def record(
    model: PPO,
    norm: VecNormalize,
    reference: Reference,
    use_reference: bool,
    steps: int,
    noise: float = 0.0,
    rng: np.random.Generator | None = None,
) -> Walk:
    """`steps` steps of every environment, walked by the reference or the clone (its mean
    action), with `noise` on what it does, all labelled with the reference's clean action.

    Not :func:`baselines.rollout.first_episodes`: a walk of a fixed length across
    episodes, through the training ``VecNormalize`` (whose statistics it updates, as
    PPO's rollouts do), labelled by the teacher; an episode's end is read alike
    (:func:`~baselines.rollout.time_limited`).
    """
    rng = rng or np.random.default_rng(0)
    dim = cast(HexapodVecEnv, norm.unwrapped).config.action_dim
    obs = cast(np.ndarray, norm.reset())
    shape = (steps, norm.num_envs)
    raw_obs = np.zeros((*shape, obs.shape[1]), dtype=np.float32)
    labels = np.zeros((*shape, dim), dtype=np.float32)
    rewards, terminated, truncated = np.zeros(shape), np.zeros(shape, bool), np.zeros(shape, bool)
    successes = []
    for t in range(steps):
        raw_obs[t] = cast(np.ndarray, norm.get_original_obs())
        labels[t] = reference(raw_obs[t])
        action = labels[t] if use_reference else model.predict(obs, deterministic=True)[0]
        if noise > 0:
            action = np.clip(action + rng.normal(0.0, noise, action.shape), -1.0, 1.0)
        stepped, _, done, infos = norm.step(action)
        obs = cast(np.ndarray, stepped)
        rewards[t] = norm.get_original_reward()
        for i in np.flatnonzero(done):
            successes.append(float(infos[i]["success"]))
            truncated[t, i] = time_limited(infos[i])
            terminated[t, i] = not truncated[t, i]
    return Walk(raw_obs, labels, rewards, terminated, truncated, successes)


def fit_actor(
    model: PPO,
    norm: VecNormalize,
    walks: list[Walk],
    args: PretrainArgs,
    rng: np.random.Generator,
    threads: int,
) -> float:
    """The policy's mean action fitted to every label so far; the last epoch's mean MSE."""
    obs = normalised_obs(norm, walks)
    labels = np.concatenate([w.labels.reshape(-1, w.labels.shape[-1]) for w in walks])

    def loss(batch: np.ndarray) -> torch.Tensor:
        distribution = model.policy.get_distribution(torch.as_tensor(obs[batch])).distribution
        mean = cast(torch.distributions.Normal, distribution).mean
        return torch.nn.functional.mse_loss(mean, torch.as_tensor(labels[batch]))

    return descend(model, loss, len(obs), args, rng, threads)


def fit_value(
    model: PPO,
    norm: VecNormalize,
    walks: list[Walk],
    args: PretrainArgs,
    rng: np.random.Generator,
    threads: int,
) -> float:
    """The value function fitted to the walks' discounted, normalised returns; the last MSE.

    Every round's, not the last alone: a round has one episode per environment,
    and on those few a critic learns each episode's return by its command.
    """
    returns = [discounted_returns(norm.normalize_reward(w.rewards), w, model.gamma) for w in walks]
    obs = normalised_obs(norm, walks)
    targets = np.concatenate([r.reshape(-1, 1) for r in returns]).astype(np.float32)

    def loss(batch: np.ndarray) -> torch.Tensor:
        values = model.policy.predict_values(torch.as_tensor(obs[batch]))
        return torch.nn.functional.mse_loss(values, torch.as_tensor(targets[batch]))

    return descend(model, loss, len(obs), args, rng, threads)


def normalised_obs(norm: VecNormalize, walks: list[Walk]) -> np.ndarray:
    """Every walk's raw observations, one row a step, under `norm`'s statistics now."""
    return np.concatenate([norm.normalize_obs(w.obs.reshape(-1, w.obs.shape[-1])) for w in walks])


def discounted_returns(rewards: np.ndarray, walk: Walk, gamma: float) -> np.ndarray:
    """Each step's discounted return within its episode.

    After a fall nothing more is earned. Where the walk was cut (the time limit,
    or the round's end) it would have gone on: the rest is the round's mean
    reward for ever, mean / (1 - gamma), the steady walk's value.
    """
    rest = rewards.mean() / (1.0 - gamma)
    returns = np.zeros_like(rewards)
    following = np.full(rewards.shape[1], rest)
    for t in reversed(range(len(rewards))):
        following = np.where(walk.truncated[t], rest, following)
        following = np.where(walk.terminated[t], 0.0, following)
        following = rewards[t] + gamma * following
        returns[t] = following
    return returns


def descend(
    model: PPO,
    loss: Callable[[np.ndarray], torch.Tensor],
    n: int,
    args: PretrainArgs,
    rng: np.random.Generator,
    threads: int,
) -> float:
    """`args.epochs` passes of Adam over `n` samples in shuffled batches; the last pass's mean."""
    optimizer = torch.optim.Adam(model.policy.parameters(), lr=args.learning_rate)
    walking_threads = torch.get_num_threads()
    torch.set_num_threads(threads)
    model.policy.set_training_mode(True)
    last: list[float] = []
    for _ in range(args.epochs):
        order = rng.permutation(n)
        last = []
        for begin in range(0, n, args.batch_size):
            value = loss(order[begin : begin + args.batch_size])
            optimizer.zero_grad()
            value.backward()
            optimizer.step()
            last.append(value.item())
    model.policy.set_training_mode(False)
    torch.set_num_threads(walking_threads)
    return float(np.mean(last))
