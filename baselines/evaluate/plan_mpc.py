"""Model-predictive control from saved states: CEM over the gait's modulation on the 28 mm stairs.

A baseline that needs no training. Every ``replan_steps`` control steps the
planner takes the real environment's whole state (``HexapodEnv.get_state``),
restores it into each of ``candidates`` environments of a
:class:`~hexapod_gym.HexapodVectorEnv` of the same configuration, rolls them
out ``horizon_steps`` steps ahead, one candidate per environment, and applies
the best candidate's first ``replan_steps`` steps to the real environment. Its
model is the simulator itself, so the rollouts are exact: the first planned
step is the step the real environment then takes (``tests/test_state.py``).

A candidate is the paper's gait with a constant modulation over the horizon:
the four factors of gait modulation (``task.action.modulation``: stride, step
height, period and turn, each in [-1, 1]; 0 is the paper's gait) and no joint
or foot residual. Cross-entropy: the mean starts at the last plan (at 0, the
gait, at the episode's start), ``cem_iterations`` rounds draw candidates around
it (the mean itself and the gait among them), score each by its return over the
horizon (the task's own reward, nothing added; an episode that ends in the
horizon stops scoring there), and refit the mean and spread to the best
``elites``.

The environment is ``configs/train/stairs_hard.toml``'s (8 rises of 28 mm,
where the gait climbs none; its randomisation and reset noise) with gait
modulation on. Its parameters were chosen on seeds 50000+ (``--seed 50000``);
the report's figures are of the held-out seeds 10000-10009 (docs/RESULTS.md):

    .venv/bin/python -m baselines.evaluate.plan_mpc --seed 10000 --episodes 10 --out runs/plan_mpc

writes ``runs/plan_mpc/plan_mpc.json`` (each episode's success, return, steps
and wall time, and the gait's on the same seeds).
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tyro

from baselines.config import CONFIGS, load
from hexapod_gym import HexapodEnv, HexapodVectorEnv

#: The hard stairs' environment keys (and their held-out seeds, 10000+).
STAIRS_HARD = CONFIGS / "stairs_hard.toml"
#: The modulation's four factors follow the 18 joint (or foot) actions.
MODULATION = slice(18, 22)


@dataclass
class Args:
    """The planner's options (each a command-line flag)."""

    seed: int = 50000
    """the first episode's seed; episode i is seeded seed + i (held out: 10000)"""
    episodes: int = 1
    """episodes to plan, one after another"""
    candidates: int = 12
    """candidates per CEM round, one environment of the planning vector env each"""
    cem_iterations: int = 2
    """CEM rounds per plan"""
    elites: int = 3
    """best candidates the mean and spread are refitted to"""
    horizon_steps: int = 50
    """steps each candidate is rolled out (2 s at the 0.04 s control period)"""
    replan_steps: int = 25
    """steps of the real episode between plans (1 s)"""
    init_std: float = 0.5
    """spread of the first round's candidates around the mean, per factor"""
    num_threads: int = 2
    """threads of the planning vector env's pool"""
    gait: bool = True
    """also run the gait (a zero action) on the same seeds, for the comparison"""
    out: Path | None = None
    """folder for plan_mpc.json (None: print only)"""
    overrides: tyro.conf.Suppress[dict[str, Any]] = field(default_factory=dict)
    """environment keys beyond stairs_hard.toml's [env] (tests: a shorter episode)"""


def env_keys(overrides: dict[str, Any]) -> dict[str, Any]:
    """The hard stairs' environment keys with gait modulation on, then ``overrides``."""
    keys = load(STAIRS_HARD).training_env()
    keys["task.action.modulation.enabled"] = True
    keys.update(overrides)
    return keys


class Planner:
    """CEM over a constant modulation, rolled out in restored copies of the real env."""

    def __init__(self, args: Args, keys: dict[str, Any]) -> None:
        self.args = args
        self.rollouts = HexapodVectorEnv(
            num_envs=args.candidates,
            task="stairs",
            num_threads=args.num_threads,
            seed=0,
            **keys,
        )
        self.dim = self.rollouts.config.action_dim
        self.mean = np.zeros(4)
        self.rng = np.random.default_rng(0)

    def reset(self, seed: int) -> None:
        """A new episode: the plan starts from the gait, the draws from ``seed``."""
        self.mean = np.zeros(4)
        self.rng = np.random.default_rng(seed)

    def returns(self, state: bytes, factors: np.ndarray) -> np.ndarray:
        """Each candidate's return over the horizon from ``state`` (factors ``[K, 4]``)."""
        k = self.args.candidates
        self.rollouts.set_state(None, [state] * k)
        actions = np.zeros((k, self.dim), dtype=np.float32)
        actions[:, MODULATION] = factors
        total = np.zeros(k)
        alive = np.ones(k, dtype=bool)
        for _ in range(self.args.horizon_steps):
            _, reward, terminated, truncated, _ = self.rollouts.step(actions)
            total += np.where(alive, reward, 0.0)
            alive &= ~(terminated | truncated)
            if not alive.any():
                break
        return total

    def plan(self, state: bytes) -> np.ndarray:
        """The modulation to apply next: CEM from the last plan."""
        a = self.args
        mean, std = self.mean.copy(), np.full(4, a.init_std)
        best, best_return = mean, -np.inf
        for _ in range(a.cem_iterations):
            factors = np.clip(mean + std * self.rng.standard_normal((a.candidates, 4)), -1, 1)
            factors[0] = mean
            factors[1] = 0.0  # the gait itself is always a candidate
            returns = self.returns(state, factors)
            order = np.argsort(-returns, kind="stable")
            if returns[order[0]] > best_return:
                best, best_return = factors[order[0]].copy(), returns[order[0]]
            elites = factors[order[: a.elites]]
            mean, std = elites.mean(axis=0), elites.std(axis=0) + 0.05
        self.mean = best
        return best

    def close(self) -> None:
        self.rollouts.close()


def run_episode(env: HexapodEnv, seed: int, planner: Planner | None, replan: int) -> dict:
    """One episode of ``env`` from ``seed``: planned, or the gait with ``planner`` None."""
    env.reset(seed=seed)
    if planner is not None:
        planner.reset(seed)
    action = np.zeros(env.config.action_dim, dtype=np.float32)
    total, steps, start = 0.0, 0, time.perf_counter()
    plans: list[list[float]] = []
    while True:
        if planner is not None and steps % replan == 0:
            action[MODULATION] = planner.plan(env.get_state())
            plans.append([round(float(v), 3) for v in action[MODULATION]])
        _, reward, terminated, truncated, info = env.step(action)
        total += reward
        steps += 1
        if terminated or truncated:
            break
    wall_s = time.perf_counter() - start
    return {
        "seed": seed,
        "success": bool(info["is_success"]),
        "return": round(total, 3),
        "steps": steps,
        "simulated_s": round(steps * env.dt, 2),
        "wall_s": round(wall_s, 2),
        "height_gained_m": round(float(info["height_gained"]), 4),
        "distance_m": round(float(info["distance"]), 3),
        "plans": plans,
    }


def main(args: Args) -> dict[str, Any]:
    keys = env_keys(args.overrides)
    env = HexapodEnv("stairs", **keys)
    planner = Planner(args, keys)
    seeds = [args.seed + i for i in range(args.episodes)]
    report: dict[str, Any] = {"args": {**asdict(args), "out": str(args.out)}, "env": keys}
    planned = []
    for seed in seeds:
        episode = run_episode(env, seed, planner, args.replan_steps)
        planned.append(episode)
        print(
            f"planned seed {seed}: success {episode['success']}, return {episode['return']}, "
            f"{episode['simulated_s']} s simulated in {episode['wall_s']} s"
        )
    report["planned"] = planned
    simulated = sum(e["simulated_s"] for e in planned)
    report["planned_success_rate"] = float(np.mean([e["success"] for e in planned]))
    report["planned_wall_s_per_simulated_s"] = sum(e["wall_s"] for e in planned) / simulated
    if args.gait:
        gait = [run_episode(env, seed, None, args.replan_steps) for seed in seeds]
        report["gait"] = [{k: v for k, v in e.items() if k != "plans"} for e in gait]
        report["gait_success_rate"] = float(np.mean([e["success"] for e in gait]))
    planner.close()
    env.close()
    summary = {k: v for k, v in report.items() if k.endswith(("rate", "simulated_s"))}
    print(json.dumps(summary, indent=1))
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "plan_mpc.json").write_text(json.dumps(report, indent=1) + "\n")
    return report


if __name__ == "__main__":
    main(tyro.cli(Args))
