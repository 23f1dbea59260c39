"""Trained policies that ship with the package, in plain numpy.

```python
from hexapod_gym import policies

policy = policies.load("stairs_hard")  # policies.available() lists the names
env = policy.make_env()  # the task and keyword arguments it was trained with
obs, _ = env.reset(seed=10000)
obs, reward, terminated, truncated, info = env.step(policy(obs))
```

A :class:`Policy` is the deterministic action of a Stable-Baselines3 PPO
``MlpPolicy`` (the mean of its Gaussian: the action net on the policy MLP's
latent, clipped to the action Box, as ``model.predict(obs, deterministic=True)``
gives it) with the ``VecNormalize`` observation statistics it was trained with
built in. It needs numpy only: neither torch nor Stable-Baselines3 is imported
to load or run one. It maps one environment's observation ``[obs_dim]`` to one
action ``[action_dim]``, or a batch ``[N, obs_dim]`` (a vector env's) to
``[N, action_dim]``.

Each policy is two files under ``hexapod_gym/policies/data/``, carried by the
wheel: ``<name>.npz`` (the weights, float32, and the normalisation statistics,
float64) and ``<name>.json`` (what a user needs to know: the task, the
environment's keyword arguments, the observation layout it expects, the
training config, commit and seed, and the report it reproduces, with the npz's
SHA-256). :func:`export` writes both from a training run; it needs
Stable-Baselines3, imported only when called. :func:`load` also takes the path
of an exported ``.json`` or ``.npz`` (a policy of your own).

The environment a policy expects is ``make_env()``: the task and
``env_kwargs``, which are the training config's ``[env]`` (``train.json``'s
``args.env``), its ``[eval.env]`` on top, and no curriculum and no start along
the plan (the episodes `python -m baselines.evaluate.policy` judges). Keyword arguments of
``make_env`` override them (``render_mode="rgb_array"``, another physics step
for a sim-to-sim check, ...).

The numpy actions equal SB3's to about 1e-6 (the network runs in float64 here,
float32 in torch), not bit for bit: contacts amplify such differences, so an
episode is not the report's step for step, but a new draw of the same policy.
``policy.evaluate(20)`` reruns 20 of the report's held-out seeds; its successes
should reach ``policy.report.minimum_successes(20)`` (a binomial bound, see
:meth:`Report.minimum_successes`).

Adding a policy is one call from the repository's root, after
`python -m baselines.evaluate.policy` has written the run's report::

    policies.export(
        "runs/course_s0/best_model.zip",
        "runs/course_s0/best_vecnormalize.pkl",
        "hexapod_gym/python/hexapod_gym/policies/data/course_random",
        commit="<the commit it trained at>",
        report="runs/eval_course_s0/evaluate.json",
        report_source="docs/experiments/course_random.md#<its section>",
    )
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexapod_gym.env import HexapodEnv
from hexapod_gym.vector import HexapodVectorEnv

__all__ = [
    "FORMAT",
    "JUDGED_OVERRIDES",
    "Evaluation",
    "Policy",
    "Report",
    "available",
    "export",
    "load",
    "make_env",
]

#: The file format's name and version, written into every policy's JSON.
FORMAT = "hexapod_gym.policy/1"

#: What the episodes a policy is judged on set, whatever it trained with: no terrain
#: curriculum and every episode from the plan's start (`baselines.config`'s
#: ``EVALUATION_OVERRIDES``). Part of every exported policy's ``env_kwargs``.
JUDGED_OVERRIDES: Mapping[str, Any] = MappingProxyType(
    {"task.curriculum.enabled": False, "task.start.along_plan": False}
)

_Activation = Callable[[NDArray[np.float64]], NDArray[np.float64]]

#: The activations an exported MLP may use, by SB3's (torch's) class name, with torch's
#: default parameters (SB3 builds ``activation_fn()``).
ACTIVATIONS: Mapping[str, _Activation] = MappingProxyType(
    {
        "Tanh": np.tanh,
        "ReLU": lambda x: np.maximum(x, 0.0),
        "ELU": lambda x: np.where(x > 0.0, x, np.expm1(np.minimum(x, 0.0))),
        "LeakyReLU": lambda x: np.where(x > 0.0, x, 0.01 * x),
        "SiLU": lambda x: x / (1.0 + np.exp(-x)),
    }
)

_DATA = "data"
_NAME = re.compile(r"[a-z][a-z0-9_]*")
_REAL_KINDS = "fiu"


@dataclass(frozen=True)
class Report:
    """The held-out evaluation a policy ships with, and what a rerun must reach.

    Attributes:
        success: the share of the episodes that succeeded.
        episodes: how many episodes, on seeds ``first_seed``, ``first_seed + 1``, ...
        first_seed: the first episode's seed.
        source: where the report is written (a document and section).
        command: the command that made it (`baselines.evaluate.policy`'s), if known.
        failed_seeds: the seeds whose episode failed, if known.
    """

    success: float
    episodes: int
    first_seed: int
    source: str = ""
    command: str = ""
    failed_seeds: tuple[int, ...] = ()

    def minimum_successes(
        self, episodes: int, confidence: float = 0.9, false_alarm: float = 0.01
    ) -> int:
        """The fewest successes in ``episodes`` new episodes that still agree with the report.

        The report's ``success`` of ``self.episodes`` episodes bounds the policy's
        true rate from below at ``p``, the one-sided ``confidence`` Clopper-Pearson
        bound; the result is the largest ``k`` with ``P(X < k) <= false_alarm`` for
        ``X ~ Binomial(episodes, p)``: a policy as good as its report falls short of
        it in at most ``false_alarm`` of reruns. For 99 % of 100 episodes (``p`` =
        96.2 %) and 20 episodes: 17 (85 %); ``P(X < 17)`` is 0.6 % at 96.2 % and
        0.004 % at 99 %.
        """
        successes = round(self.success * self.episodes)
        p = _lower_confidence_bound(successes, self.episodes, 1.0 - confidence)
        k = 0
        while k < episodes and _binomial_cdf(k, episodes, p) <= false_alarm:
            k += 1  # P(X < k + 1) = P(X <= k) is still small enough
        return k


@dataclass(frozen=True)
class Evaluation:
    """The first episode of each seed in ``seeds``, as :meth:`Policy.evaluate` ran them.

    Attributes:
        seeds: the environments' seeds, one episode each.
        success: whether each episode ended in the task's success (``info["success"]``
            at its last step).
        returns: each episode's undiscounted return (the task's reward).
        steps: each episode's length in control steps.
    """

    seeds: tuple[int, ...]
    success: NDArray[np.bool_]
    returns: NDArray[np.float64]
    steps: NDArray[np.int64]

    @property
    def success_rate(self) -> float:
        """The share of the episodes that succeeded."""
        return float(np.mean(self.success))


class Policy:
    """A trained policy: observation(s) in, the deterministic action(s) out (numpy only).

    Built by :func:`load`. Calling it normalises the observation with the
    training's ``VecNormalize`` statistics (``clip((obs - mean) / sqrt(var +
    epsilon), -clip_obs, clip_obs)``, rounded to float32 as SB3 does), runs the
    policy MLP and the action net, and clips the result to the action Box.

    Attributes:
        name: the policy's name (its files' stem).
        metadata: the whole JSON metadata, read-only.
        task: the task it was trained on (``hexapod_gym.TASKS``).
        env_id: the task's Gymnasium id when it was exported (e.g. ``hexapod_gym/Stairs-v2``).
        env_kwargs: the keyword arguments of the environment it expects (see the module docs).
        obs_dim: the observation's length.
        action_dim: the action's length.
        config: the training config it was trained with (a path in the repository).
        commit: the git commit it was trained at.
        seed: the training seed.
        report: the held-out evaluation it reproduces (:class:`Report`).
    """

    def __init__(self, metadata: Mapping[str, Any], arrays: Mapping[str, NDArray[Any]]) -> None:
        if metadata.get("format") != FORMAT:
            raise ValueError(
                f"policy {metadata.get('name')!r}: format {metadata.get('format')!r}, "
                f"this package reads {FORMAT!r}"
            )
        self.metadata: Mapping[str, Any] = MappingProxyType(dict(metadata))
        self.name: str = metadata["name"]
        self.task: str = metadata["task"]
        self.env_id: str = metadata["env_id"]
        self.env_kwargs: Mapping[str, Any] = MappingProxyType(dict(metadata["env_kwargs"]))
        training = metadata["training"]
        self.config: str = training["config"]
        self.commit: str = training["commit"]
        self.seed: int = training["seed"]
        report = dict(metadata["report"])
        report["failed_seeds"] = tuple(report.get("failed_seeds", ()))
        self.report: Report = Report(**report)
        network = metadata["network"]
        activation = network["activation"]
        if activation not in ACTIVATIONS:
            raise ValueError(
                f"policy {self.name!r}: activation {activation!r}, not one of {sorted(ACTIVATIONS)}"
            )
        self._activation = ACTIVATIONS[activation]
        # float64 inside: SB3's float32 forward pass is then the only rounding compared.
        self._layers = [
            (
                np.asarray(arrays[f"pi_{i}_weight"], np.float64).T.copy(),
                np.asarray(arrays[f"pi_{i}_bias"], np.float64),
            )
            for i in range(len(network["pi"]))
        ]
        self._action = (
            np.asarray(arrays["action_weight"], np.float64).T.copy(),
            np.asarray(arrays["action_bias"], np.float64),
        )
        self._low = np.asarray(arrays["action_low"], np.float32)
        self._high = np.asarray(arrays["action_high"], np.float32)
        self.obs_dim: int = int(metadata["observation"]["dim"])
        self.action_dim: int = int(self._low.shape[0])
        self._normalisation: tuple[NDArray[np.float64], NDArray[np.float64], float] | None = None
        norm = metadata["normalization"]
        if norm is not None:
            scale = np.sqrt(np.asarray(arrays["obs_var"], np.float64) + float(norm["epsilon"]))
            mean = np.asarray(arrays["obs_mean"], np.float64)
            self._normalisation = (mean, scale, float(norm["clip_obs"]))
        inputs = self._layers[0][0].shape[0] if self._layers else self._action[0].shape[0]
        if inputs != self.obs_dim or self._action[0].shape[1] != self.action_dim:
            raise ValueError(
                f"policy {self.name!r}: the weights take {inputs} inputs and give "
                f"{self._action[0].shape[1]} actions; the metadata says {self.obs_dim} "
                f"and {self.action_dim}"
            )

    def __repr__(self) -> str:
        return (
            f"<Policy {self.name!r}: {self.task}, obs {self.obs_dim} -> action "
            f"{self.action_dim}, report {self.report.success:.0%} on "
            f"{self.report.episodes} held-out seeds>"
        )

    def __call__(self, observation: Any) -> NDArray[np.float32]:
        """The deterministic action for one observation ``[obs_dim]`` or a batch ``[N, obs_dim]``.

        Returns:
            float32 ``[action_dim]`` or ``[N, action_dim]``, inside the action Box.

        Raises:
            ValueError: the observation's shape is neither ``[obs_dim]`` nor ``[N, obs_dim]``.
            TypeError: the observation is not real numbers.
        """
        x = self.normalize(observation).astype(np.float64)
        for weight, bias in self._layers:
            x = self._activation(x @ weight + bias)
        weight, bias = self._action
        action = (x @ weight + bias).astype(np.float32)
        return np.clip(action, self._low, self._high)

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], None]:
        """SB3's ``predict`` signature (for code written for a PPO model): ``(action, None)``.

        ``observation`` is raw: the normalisation is built in, so do not pass it
        through a ``VecNormalize`` first.

        Raises:
            ValueError: ``deterministic=False`` (a shipped policy keeps no action
                noise), or a malformed observation (see :meth:`__call__`).
        """
        if not deterministic:
            raise ValueError(
                f"policy {self.name!r} is deterministic: it keeps no action noise "
                "(deterministic=False is not supported)"
            )
        return self(observation), None

    def normalize(self, observation: Any) -> NDArray[np.float32]:
        """``observation`` as the policy's network sees it (``VecNormalize.normalize_obs``).

        Raises:
            ValueError: the shape is neither ``[obs_dim]`` nor ``[N, obs_dim]``.
            TypeError: the observation is not real numbers.
        """
        obs = np.asarray(observation)
        if obs.dtype.kind not in _REAL_KINDS:
            raise TypeError(
                f"policy {self.name!r}: the observation must be real numbers, got dtype {obs.dtype}"
            )
        if obs.ndim not in (1, 2) or obs.shape[-1] != self.obs_dim:
            raise ValueError(
                f"policy {self.name!r}: observation of shape {obs.shape}; expected "
                f"({self.obs_dim},) for one environment or (N, {self.obs_dim}) for N "
                f"(the {self.task} task with this policy's env_kwargs: policy.make_env())"
            )
        if self._normalisation is None:
            return obs.astype(np.float32)
        mean, scale, clip = self._normalisation
        return np.clip((obs - mean) / scale, -clip, clip).astype(np.float32)

    def make_env(self, **overrides: Any) -> HexapodEnv:
        """The environment this policy expects: its task and ``env_kwargs``, then ``overrides``.

        Raises:
            ValueError: the environment's observation layout is not the policy's
                (the package's task changed its observation since the export).
        """
        env = HexapodEnv(self.task, **{**self.env_kwargs, **overrides})
        self._check_layout(env.obs_slices, env)
        return env

    def make_vector_env(self, num_envs: int, **overrides: Any) -> HexapodVectorEnv:
        """``num_envs`` of :meth:`make_env`'s environments in one :class:`HexapodVectorEnv`.

        ``overrides`` also take the vector env's own arguments (``num_threads``,
        ``autoreset_mode``, ...); environment ``i`` of ``reset(seed=s)`` is seeded ``s + i``.

        Raises:
            ValueError: the environment's observation layout is not the policy's.
        """
        env = HexapodVectorEnv(num_envs, self.task, **{**self.env_kwargs, **overrides})
        self._check_layout(env.obs_slices, env)
        return env

    def evaluate(self, episodes: int = 20, seed: int | None = None, **overrides: Any) -> Evaluation:
        """One episode on each of the seeds ``seed``, ..., ``seed + episodes - 1``, side by side.

        Runs a :meth:`make_vector_env` of ``episodes`` environments (on every
        core; ``num_threads=`` in ``overrides`` to choose) until each one's first
        episode ends. Episode ``k`` is the one a single :meth:`make_env`
        environment gives after ``reset(seed=seed + k)``. ``seed`` defaults to
        the report's first seed, so ``evaluate(policy.report.episodes)`` reruns the report.
        """
        first = self.report.first_seed if seed is None else int(seed)
        env = self.make_vector_env(episodes, **overrides)
        try:
            obs, _ = env.reset(seed=first)
            done = np.zeros(episodes, dtype=bool)
            success = np.zeros(episodes, dtype=bool)
            returns = np.zeros(episodes)
            steps = np.zeros(episodes, dtype=np.int64)
            while not done.all():
                obs, reward, terminated, truncated, infos = env.step(self(obs))
                live = ~done
                returns[live] += reward[live]
                steps[live] += 1
                ended = live & (terminated | truncated)
                success[ended] = infos["success"][ended] > 0.5
                done |= ended
        finally:
            env.close()
        return Evaluation(tuple(range(first, first + episodes)), success, returns, steps)

    def _check_layout(self, slices: Mapping[str, slice], env: Any) -> None:
        expected = [tuple(group) for group in self.metadata["observation"]["groups"]]
        actual = [(name, s.start, s.stop) for name, s in slices.items()]
        if actual != expected:
            env.close()
            raise ValueError(
                f"policy {self.name!r} expects the observation layout {expected}; this "
                f"environment's is {actual} (the {self.env_id} task of an older package?)"
            )


def available() -> list[str]:
    """The names of the shipped policies, sorted."""
    data = resources.files(__name__).joinpath(_DATA)
    return sorted(
        entry.name.removesuffix(".json")
        for entry in data.iterdir()
        if entry.name.endswith(".json") and _NAME.fullmatch(entry.name.removesuffix(".json"))
    )


def load(name: str | os.PathLike[str]) -> Policy:
    """A shipped policy by name (:func:`available`), or an exported one by path.

    Args:
        name: a shipped policy's name (``"stairs_hard"``), or the path of an
            exported policy's ``.json`` or ``.npz`` (the other file beside it).

    Raises:
        ValueError: no shipped policy of that name (the message lists them), a
            policy file of another format, or an npz that is not the JSON's.
        FileNotFoundError: a path that does not exist.
    """
    if isinstance(name, os.PathLike) or str(name).endswith((".json", ".npz")):
        path = Path(name)
        meta_bytes = path.with_suffix(".json").read_bytes()
        npz_bytes = path.with_suffix(".npz").read_bytes()
    else:
        names = available()
        if name not in names:
            raise ValueError(
                f"no shipped policy {name!r}; the shipped policies are: {', '.join(names)} "
                "(or give the path of an exported policy's .json)"
            )
        data = resources.files(__name__).joinpath(_DATA)
        meta_bytes = data.joinpath(f"{name}.json").read_bytes()
        npz_bytes = data.joinpath(f"{name}.npz").read_bytes()
    metadata = json.loads(meta_bytes)
    digest = hashlib.sha256(npz_bytes).hexdigest()
    if digest != metadata.get("npz_sha256"):
        raise ValueError(
            f"policy {metadata.get('name')!r}: its .npz (sha256 {digest[:12]}...) is not the "
            f"one its .json describes ({str(metadata.get('npz_sha256'))[:12]}...)"
        )
    with np.load(io.BytesIO(npz_bytes), allow_pickle=False) as arrays:
        return Policy(metadata, {key: arrays[key] for key in arrays.files})


def make_env(name: str | os.PathLike[str], **overrides: Any) -> HexapodEnv:
    """``load(name).make_env(**overrides)``: the environment that policy expects."""
    return load(name).make_env(**overrides)


def export(
    model_zip: str | os.PathLike[str],
    vecnormalize_pkl: str | os.PathLike[str] | None,
    out: str | os.PathLike[str],
    *,
    commit: str,
    report: str | os.PathLike[str] | Report | Mapping[str, Any],
    train_json: str | os.PathLike[str] | None = None,
    report_policy: str | None = None,
    report_source: str | None = None,
    notes: str | None = None,
    check_observations: int = 256,
) -> Policy:
    """Writes an SB3 PPO run's policy as ``<out>.npz`` and ``<out>.json``; needs Stable-Baselines3.

    See :func:`hexapod_gym.policies._export.export` for the arguments. To ship
    a policy, give ``out`` as ``hexapod_gym/python/hexapod_gym/policies/data/<name>``.
    """
    from hexapod_gym.policies._export import export as _export  # SB3 only when called

    return _export(
        model_zip,
        vecnormalize_pkl,
        out,
        commit=commit,
        report=report,
        train_json=train_json,
        report_policy=report_policy,
        report_source=report_source,
        notes=notes,
        check_observations=check_observations,
    )


def _binomial_cdf(k: int, n: int, p: float) -> float:
    """``P(X <= k)`` for ``X ~ Binomial(n, p)``."""
    return sum(math.comb(n, i) * p**i * (1.0 - p) ** (n - i) for i in range(k + 1))


def _lower_confidence_bound(successes: int, n: int, alpha: float) -> float:
    """The one-sided Clopper-Pearson lower bound: ``p`` with ``P(X >= successes | p) = alpha``."""
    if successes == 0:
        return 0.0
    low, high = 0.0, 1.0
    for _ in range(60):  # bisection: P(X >= successes) rises with p
        mid = (low + high) / 2.0
        if 1.0 - _binomial_cdf(successes - 1, n, mid) < alpha:
            low = mid
        else:
            high = mid
    return low
