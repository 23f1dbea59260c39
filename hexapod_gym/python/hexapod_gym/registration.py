"""Gymnasium ids of the tasks: one per shipped task, the names of ``hexapod_gym.TASKS``.

A task's id is its name in CamelCase with the tasks' version: ``straight`` is
``hexapod_gym/Straight-v2``, ``straight_random`` is ``hexapod_gym/StraightRandom-v2``;
:data:`ENV_IDS` maps every task to its id.

``import hexapod_gym`` registers them. Each id's ``max_episode_steps`` is the
task's duration over the control period (``Config(task).max_episode_steps``), and its
``vector_entry_point`` is :class:`hexapod_gym.HexapodVectorEnv`, so that

```python
gymnasium.make_vec("hexapod_gym/Straight-v2", num_envs=64, vectorization_mode="vector_entry_point")
```

returns the native Rust vector environment instead of N Python copies.
"""

from __future__ import annotations

import gymnasium

from hexapod_gym._core import TASKS, Config

__all__ = ["ENV_IDS", "register_envs"]

#: Task name -> Gymnasium id (``straight_random`` -> ``hexapod_gym/StraightRandom-v2``).
ENV_IDS: dict[str, str] = {
    task: "hexapod_gym/" + "".join(word.capitalize() for word in task.split("_")) + "-v2"
    for task in TASKS
}


def register_envs() -> None:
    """Registers every task's id with Gymnasium (again registering is a no-op)."""
    for task, env_id in ENV_IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="hexapod_gym.env:HexapodEnv",
            vector_entry_point="hexapod_gym.vector:HexapodVectorEnv",
            max_episode_steps=Config(task).max_episode_steps,
            kwargs={"task": task},
        )
