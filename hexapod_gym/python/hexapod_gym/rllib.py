"""Ray RLlib: PPO on the hexapod, one native vector env per env runner, on one machine or many.

Needs the ``rllib`` extra (``pip install "hexapod_gym[rllib]"``: ``ray[rllib]``; torch
comes with the ``train`` or ``sb3`` extra). :func:`ppo_config` returns an RLlib
``PPOConfig`` whose env runners each build one :class:`~hexapod_gym.HexapodVectorEnv`
through ``gymnasium.make_vec`` with ``VectorizeMode.VECTOR_ENTRY_POINT``: the runner's
``num_envs_per_env_runner`` environments step in Rust on ``num_threads`` rayon
threads, not as Python copies.

```python
import ray
from hexapod_gym.rllib import ppo_config

ray.init()  # or ray.init(address="auto") on a running cluster
algo = ppo_config("straight", num_env_runners=2, num_envs_per_env_runner=16).build_algo()
print(algo.train()["env_runners"]["episode_return_mean"])
```

What it settles for you:

- **The package in every worker.** The env creator is this module's
  :func:`make_runner_env`, registered with RLlib as ``"hexapod_gym_vector"``; the
  runners unpickle it by reference, so each worker process imports ``hexapod_gym``
  (and its Gymnasium ids) before it builds an env.
- **Autoreset.** RLlib's single-agent env runner takes the observation after an
  episode's end as the next episode's first: Gymnasium's NEXT_STEP convention, the
  vector env's default. Asking for ``autoreset_mode=SAME_STEP`` is an error (RLlib
  would silently shift one transition per episode).
- **Seeds that do not overlap.** RLlib resets runner ``r`` once with ``seed + r``
  (evaluation runners ``seed + 1_000_000 + r``). Environment ``i`` of a
  ``HexapodVectorEnv`` reset with ``s`` takes ``s + i``, so neighbouring runners
  would share all but one seed; :class:`RunnerSeeds` spaces them:
  runner ``r``'s environment ``i`` is seeded ``seed + r * num_envs_per_env_runner + i``.
- **Threads.** Ray does not set ``RAYON_NUM_THREADS``; each runner's vector env gets
  ``num_threads`` rayon threads, and the runner reserves as many CPUs
  (``num_cpus_per_env_runner``), so that runners on one machine do not oversubscribe it.
- **Observation normalisation**: RLlib's ``MeanStdFilter`` connector, whose
  statistics are merged across runners.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import gymnasium as gym
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper

from hexapod_gym.env import HexapodEnv
from hexapod_gym.vector import HexapodVectorEnv

if TYPE_CHECKING:
    from ray.rllib.algorithms.ppo import PPOConfig

__all__ = ["ENV_NAME", "RunnerSeeds", "make_runner_env", "ppo_config"]

#: The env_config key that is ours, not a config override of the vector env.
_SEED_KEY = "runner_base_seed"
#: The name under which :func:`make_runner_env` is registered with RLlib.
ENV_NAME = "hexapod_gym_vector"


def ppo_config(
    task: str = "straight",
    *,
    num_env_runners: int = 2,
    num_envs_per_env_runner: int = 16,
    num_threads: int = 1,
    seed: int = 0,
    **overrides: Any,
) -> PPOConfig:
    """An RLlib ``PPOConfig`` over ``HexapodVectorEnv``, one per env runner.

    Args:
        task: a shipped task's name (one of ``hexapod_gym.TASKS``), or the path of a
            task file (``.toml``, read at run time; see ``configs/tasks/base.toml``).
        num_env_runners: remote env runners (0: the driver samples itself).
        num_envs_per_env_runner: environments in each runner's vector env.
        num_threads: rayon threads per runner, and the CPUs each runner reserves.
        seed: RLlib's seed; runner ``r``'s environment ``i`` gets
            ``seed + r * num_envs_per_env_runner + i``.
        **overrides: config values of the vector env, as for
            :class:`~hexapod_gym.HexapodVectorEnv` (``duration_s=...``,
            ``"task.reward.progress"=...``); checked here, before any worker starts.

    Raises:
        ValueError: ``autoreset_mode`` other than NEXT_STEP, or counts below their minimum.
        ConfigError, UnknownKeyError: as for :class:`~hexapod_gym.HexapodVectorEnv`.
    """
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.tune.registry import register_env

    mode = AutoresetMode(overrides.pop("autoreset_mode", AutoresetMode.NEXT_STEP))
    if mode is not AutoresetMode.NEXT_STEP:
        raise ValueError(
            f"autoreset_mode: RLlib's env runners need AutoresetMode.NEXT_STEP, got {mode}: "
            "with SAME_STEP they would take each new episode's first observation as the "
            "last one's next"
        )
    if num_env_runners < 0 or num_envs_per_env_runner < 1 or num_threads < 1:
        raise ValueError(
            "expected num_env_runners >= 0, num_envs_per_env_runner >= 1 and num_threads >= 1, "
            f"got {num_env_runners}, {num_envs_per_env_runner} and {num_threads}"
        )
    # Build one environment here so that a bad key fails in the driver, not in every runner.
    HexapodVectorEnv(1, task, num_threads=1, seed=seed, **overrides).close()
    env_config = {"task": task, "num_threads": num_threads, _SEED_KEY: seed, **overrides}
    # Ray's registry (in the cluster's key-value store) is what every runner reads; the
    # creator is pickled by reference, so a runner imports this module to unpickle it.
    register_env(ENV_NAME, make_runner_env)
    return (
        PPOConfig()
        .environment(env=ENV_NAME, env_config=env_config)
        .env_runners(
            num_env_runners=num_env_runners,
            num_envs_per_env_runner=num_envs_per_env_runner,
            num_cpus_per_env_runner=num_threads,
            gym_env_vectorize_mode=gym.VectorizeMode.VECTOR_ENTRY_POINT,
            env_to_module_connector=_observation_filter,
        )
        .debugging(seed=seed)
    )


def make_runner_env(env_config: dict[str, Any]) -> VectorEnv | gym.Env:
    """RLlib's env creator: a runner's seeded vector env, or one env without ``num_envs``.

    RLlib registers this as both the entry point (called with the ``env_config`` alone)
    and the vector entry point (with ``num_envs`` added) of its own Gymnasium id, and
    ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")`` calls the latter.
    """
    config = dict(env_config)
    base_seed = config.pop(_SEED_KEY, None)
    num_envs = config.pop("num_envs", None)
    if num_envs is None:
        config.pop("num_threads", None)
        return HexapodEnv(**config)
    return RunnerSeeds(HexapodVectorEnv(num_envs, **config), base_seed)


class RunnerSeeds(VectorWrapper):
    """Spaces the seeds of RLlib's runners so that no two environments share one.

    RLlib resets runner ``r`` with ``base_seed + r``; this resets its environment ``i``
    with ``base_seed + r * num_envs + i`` instead. Other seeds pass through.
    """

    def __init__(self, env: HexapodVectorEnv, base_seed: int | None):
        super().__init__(env)
        self.vector = env
        self.base_seed = base_seed
        #: The environments' seeds at the last seeded reset (None before one).
        self.env_seeds: list[int] | None = None

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Resets the vector env, runner seeds spaced by ``num_envs``."""
        if isinstance(seed, list):
            seeds: list[int | None] = list(seed)
            return self.vector.reset(seed=seeds, options=options)
        if seed is not None and self.base_seed is not None and seed >= self.base_seed:
            runner = seed - self.base_seed
            seed = self.base_seed + runner * self.num_envs
        if seed is not None:
            self.env_seeds = [seed + i for i in range(self.num_envs)]
        return self.vector.reset(seed=seed, options=options)


def _observation_filter(env: Any = None, spaces: Any = None, device: Any = None) -> Any:
    """Running mean/std of the observations, merged across runners (RLlib's connector)."""
    from ray.rllib.connectors.env_to_module import MeanStdFilter

    return MeanStdFilter()
