"""Train a residual gait policy with Stable-Baselines3 PPO on two cores.

The policy adds a residual to the paper's analytic gait (the task's action
mode); a zero action walks the gait. Options come from a training recipe in
``configs/train/`` (``baselines.config``'s schema): ``--task NAME`` takes the recipe
called NAME, or the one recipe that trains the task NAME (a task that several train,
such as ``stairs``, is refused with their names; a task that none trains, such as
``turn``, trains with the built-in defaults); ``--config`` picks a file. Any option
given on the command line wins over the file. A run writes, under ``runs/<name>/``:

- ``model.zip`` and ``vecnormalize.pkl``: the final policy and its observation
  statistics (``python -m baselines.evaluate.policy --model runs/<name>/model.zip``
  finds the statistics beside the model);
- ``best_model.zip`` and ``best_vecnormalize.pkl``: the best evaluation so far;
- ``checkpoints/ppo_<steps>_steps.zip`` and ``ppo_vecnormalize_<steps>_steps.pkl``;
- ``tb/``: TensorBoard logs (``rollout/``, ``train/``, ``time/fps`` and the
  evaluation's ``eval/return``, ``eval/success_rate``, ``eval/gait_return``...);
- ``train.json``: the options, steps, wall time and every periodic evaluation;
- ``curve.png``: the periodic evaluation's success rate and return against
  training wall minutes, the gait's beside them.

Usage::

    python -m baselines.train.ppo --task straight             # configs/train/straight.toml
    python -m baselines.train.ppo --task stairs_hard          # configs/train/stairs_hard.toml
    python -m baselines.train.ppo --config configs/train/stairs_hard.toml --name stairs
    python -m baselines.train.ppo --resume runs/straight/checkpoints/ppo_500000_steps.zip
    python -m baselines.train.ppo --help                      # every option

With ``[pretrain] reference = "steering"``, the policy starts as a clone of that
scripted rule (baselines/train/pretrain.py: DAgger, the value function fitted too),
judged on the evaluation seeds and saved as ``checkpoints/ppo_0_steps.zip``
before PPO's first step; ``train.json``'s ``pretrain`` has what it measured.

With ``[finish] from_steps = N``, the last steps train on other episodes, for example
at a physics step drawn per episode (``task.randomization.physics_dt_s``, 2.3 x a 20 ms
step's cost on average; docs/experiments/stairs.md, 2026-12-25). At N env steps the
training environments are rebuilt with ``[finish.env]`` on top of ``[env]`` (the same
seeds; the observation statistics carry over, and each environment's curriculum level,
or with ``restart_curriculum = true`` every level goes back to the start) and PPO goes
on; ``best_model.zip`` is then chosen among the evaluations of a policy updated on
``[finish.env]`` (not one inside the finish's first rollout, which runs before its first
update).

Rayon steps the worlds on ``num_threads`` threads and torch runs the MLP on
``torch_threads`` in the rollout: on two cores, one torch thread and two rayon
threads keep both cores busy without the two pools fighting. The rollout and
the update alternate, they do not overlap, so the gradient epochs can take
``update_threads`` (both cores) while rayon's threads sleep.
"""

from __future__ import annotations

import dataclasses
import json
import pickle
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, cast

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from baselines.config import TrainArgs as Args
from baselines.config import command_line, parse_args, vecnormalize_beside
from baselines.rollout import first_episodes, headline
from baselines.train.pretrain import clone_reference
from hexapod_gym import ACTION_DIM
from hexapod_gym.sb3 import HexapodVecEnv


def make_venv(
    args: Args, num_envs: int, seed: int, evaluation: bool = False, finishing: bool = False
) -> HexapodVecEnv:
    """The training episodes ([env], with `finishing` [finish.env] on top), or with
    `evaluation` the judged ones (judged_env)."""
    overrides = args.judged_env() if evaluation else args.training_env(finishing)
    return HexapodVecEnv(
        num_envs=num_envs, task=args.task, seed=seed, num_threads=args.num_threads, **overrides
    )


class GaitComparison(BaseCallback):
    """Every `every_steps`, the deterministic policy and the analytic gait on the same seeds.

    Logs ``eval/return``, ``eval/success_rate``, ``eval/distance_m`` and the
    gait's ``eval/gait_*`` beside them, prints one line, and keeps the best
    policy by ``eval.select`` (``best_model.zip`` with ``best_vecnormalize.pkl``).
    """

    def __init__(self, args: Args, out: Path) -> None:
        super().__init__()
        self.args, self.out = args, out
        self.every = max(args.eval.every_steps // args.num_envs, 1)
        if args.eval.select not in ("return", "success"):
            raise SystemExit(f'eval.select must be "return" or "success", got {args.eval.select!r}')
        self.best: tuple[float, ...] = (-np.inf,)
        # PPO's update count before which no evaluation is a candidate for best_model.zip
        # ([finish] moves it to the switch: see `candidates_from_now_on`).
        self.candidates_after_updates = -1
        self.start: float | None = None
        self.wall_before_s = 0.0  # time spent before learn(): the clone's (pretrain.py)
        self.history: list[dict[str, float]] = []
        self.env = make_venv(args, args.eval.episodes, args.seeds.selection, evaluation=True)
        self.gait = headline(first_episodes(self.env, None, args.seeds.selection))
        # The policy's observation statistics: training's, copied in at each evaluation.
        self.norm = VecNormalize(self.env, training=False, norm_reward=False)

    def _on_training_start(self) -> None:
        # Wall minutes from the first learn() on, as train.json's wall_s ([finish] calls
        # learn() twice).
        if self.start is None:
            self.start = time.perf_counter()

    def _on_step(self) -> bool:
        if self.n_calls % self.every == 0:
            self.evaluate()
        # Stop at the budget, not at the end of the rollout it falls in: a run of N steps
        # is then the first N steps of any longer run of the same seed, and its policy
        # the one a longer run saved at N (checkpoints/ppo_<N>_steps.zip).
        return self.num_timesteps < self.args.total_timesteps

    def evaluate(self) -> dict[str, float]:
        model = cast(PPO, self.model)
        train_norm = model.get_vec_normalize_env()
        assert train_norm is not None, "training runs under VecNormalize"
        result = self.judge(model, train_norm, self.num_timesteps)
        assert self.start is not None, "evaluations run inside learn()"
        result["wall_s"] += time.perf_counter() - self.start
        result["curriculum_level"] = float(np.mean(self.training_env.unwrapped.difficulty))  # type: ignore[attr-defined]
        for key in ("return", "success_rate", "distance_m"):
            self.logger.record(f"eval/{key}", result[key])
            self.logger.record(f"eval/gait_{key}", self.gait[key])
        print(
            f"eval @ {self.num_timesteps:>9,} steps: return {result['return']:8.2f} "
            f"(gait {self.gait['return']:.2f}), success {result['success_rate']:.0%} "
            f"(gait {self.gait['success_rate']:.0%}), distance {result['distance_m']:.3f} m, "
            f"{result['wall_s'] / 60:.1f} min",
            flush=True,
        )
        self.keep_if_best(model, train_norm, result)
        return result

    def judge(self, model: PPO, norm: VecNormalize, timesteps: int) -> dict[str, float]:
        """`model` on the evaluation seeds, under `norm`'s observation statistics."""
        self.norm.obs_rms = norm.obs_rms.copy()
        episodes = first_episodes(self.env, model, self.args.seeds.selection, norm=self.norm)
        result: dict[str, float] = headline(episodes)
        result["timesteps"] = timesteps
        result["wall_s"] = self.wall_before_s
        self.history.append(result)
        return result

    def candidates_from_now_on(self, model: PPO) -> None:
        """best_model.zip is chosen afresh among the policies updated from here on: at a
        [finish] switch, the evaluations before it judged a policy never trained on
        [finish.env], and so do those inside the finish's first rollout, which runs
        before its first update."""
        self.best = (-np.inf,)
        self.candidates_after_updates = model._n_updates

    def keep_if_best(self, model: PPO, norm: VecNormalize, result: dict[str, float]) -> None:
        if model._n_updates <= self.candidates_after_updates:
            return
        score: tuple[float, ...] = (result["return"],)
        if self.args.eval.select == "success":
            score = (result["success_rate"], result["return"])
        if score > self.best:
            self.best = score
            model.save(self.out / "best_model.zip")
            norm.save(str(self.out / "best_vecnormalize.pkl"))

    def start_from_clone(self, model: PPO, norm: VecNormalize, wall_s: float) -> dict[str, float]:
        """The clone judged as the policy at 0 PPO steps, and saved as its checkpoint."""
        self.wall_before_s = wall_s
        result = self.judge(model, norm, 0)
        print(
            f"eval of the clone: return {result['return']:8.2f} (gait {self.gait['return']:.2f}), "
            f"success {result['success_rate']:.0%} (gait {self.gait['success_rate']:.0%})",
            flush=True,
        )
        folder = self.out / "checkpoints"  # CheckpointCallback's, created by learn() otherwise
        folder.mkdir(parents=True, exist_ok=True)
        model.save(folder / "ppo_0_steps.zip")
        norm.save(str(folder / "ppo_vecnormalize_0_steps.pkl"))
        self.keep_if_best(model, norm, result)
        return result


def plot_curve(
    histories: dict[str, list[dict[str, float]]],
    gait: dict[str, float],
    path: Path,
    against: str = "wall",
) -> None:
    """The periodic evaluations' success rate and return, one line per run.

    ``histories`` maps a label to train.json's ``history``; the gait's figure is
    drawn beside. ``against``: ``"wall"`` (training wall minutes) or ``"steps"``
    (env steps, which the machine's load does not stretch).
    """
    import matplotlib

    matplotlib.use("Agg")  # headless
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(8, 3.2), dpi=110)
    xlabel = "training wall time / min" if against == "wall" else "env steps / million"
    for label, history in histories.items():
        x = [h["wall_s"] / 60 if against == "wall" else h["timesteps"] / 1e6 for h in history]
        left.plot(x, [100 * h["success_rate"] for h in history], "o-", label=label)
        right.plot(x, [h["return"] for h in history], "o-")
    left.axhline(100 * gait["success_rate"], color="grey", ls="--", label="analytic gait")
    left.set(xlabel=xlabel, ylabel="success / %", ylim=(-2, 102))
    left.legend(loc="best", fontsize="small")
    right.axhline(gait["return"], color="grey", ls="--")
    right.set(xlabel=xlabel, ylabel="episode return")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


class UpdateThreads(BaseCallback):
    """torch on ``update`` threads for PPO's gradient epochs, ``rollout`` while it steps.

    The rollout and the update alternate: while the update runs, rayon's threads
    sleep, so the update can have both cores without the pools fighting.
    """

    def __init__(self, rollout: int, update: int) -> None:
        super().__init__()
        self.rollout, self.update = rollout, update

    def _on_rollout_start(self) -> None:
        torch.set_num_threads(self.rollout)

    def _on_rollout_end(self) -> None:
        torch.set_num_threads(self.update)

    def _on_step(self) -> bool:
        return True


class CurriculumLevel(BaseCallback):
    """Logs the training environments' curriculum levels after each rollout
    (``curriculum/level_mean``, ``curriculum/level_min``): 1 without a curriculum
    (``task.curriculum.enabled`` in [env])."""

    def _on_rollout_end(self) -> None:
        levels = self.training_env.unwrapped.difficulty  # type: ignore[attr-defined]
        self.logger.record("curriculum/level_mean", float(np.mean(levels)))
        self.logger.record("curriculum/level_min", float(np.min(levels)))

    def _on_step(self) -> bool:
        return True


def annealed_rate(start: float, share: float) -> Callable[[float], float]:
    """The learning rate falling linearly from `start` to 0 over the run, for a learn()
    call that ends at `share` of the run's steps: SB3's progress runs from 1 to 0 over
    each call, so a [finish] switch would otherwise take the rate to 0 at the switch and
    back up after it."""
    # 1 - (1 - p) x share, written so that a share of 1 is SB3's own rate, bit for bit.
    return lambda progress_remaining: start * (progress_remaining * share + (1.0 - share))


def learning_stages(args: Args, done: int) -> list[tuple[int, bool]]:
    """From `done` steps on: each learn() call's end in env steps, and whether it trains
    on [finish.env] (one call, or two with a [finish] switch still ahead)."""
    switch = args.finish.from_steps
    if switch is None or switch >= args.total_timesteps:
        return [(args.total_timesteps, False)]
    rollout = args.ppo.n_steps * args.num_envs
    if switch % rollout:
        raise SystemExit(
            f"[finish] from_steps = {switch:,} is not a whole number of rollouts "
            f"({args.ppo.n_steps} x {args.num_envs} = {rollout:,} env steps)"
        )
    if done >= switch:
        return [(args.total_timesteps, True)]
    return [(switch, False), (args.total_timesteps, True)]


def finish_on(
    args: Args, model: PPO, norm: VecNormalize, venv: HexapodVecEnv
) -> tuple[HexapodVecEnv, VecNormalize]:
    """Training's environments rebuilt with [finish.env], the same seeds: the observation
    and return statistics carry over, and each one's curriculum level unless
    [finish] restart_curriculum (then the new environments' start level)."""
    finishing = make_venv(
        args,
        args.num_envs,
        args.seeds.training_env_seed(args.seed, args.num_envs),
        finishing=True,
    )
    if not args.finish.restart_curriculum:
        # The construction's episodes are drawn at the start level; from each
        # environment's second episode on, the level it had reached.
        finishing.set_difficulty(venv.difficulty.tolist())
    carried = pickle.loads(pickle.dumps(norm))  # VecNormalize pickles without its venv
    carried.set_venv(VecMonitor(finishing))
    model.set_env(carried)
    venv.close()
    return finishing, carried


def build_model(args: Args, venv: HexapodVecEnv, out: Path) -> tuple[PPO, VecNormalize]:
    """A new PPO on a fresh VecNormalize, or the checkpoint of --resume and its statistics."""
    monitored = VecMonitor(venv)
    tb = str(out / "tb") if args.tensorboard else None
    if args.resume is not None:
        stats = vecnormalize_beside(args.resume)
        if not args.resume.exists() or not stats.exists():
            raise SystemExit(f"--resume needs {args.resume} and {stats}")
        norm = VecNormalize.load(str(stats), monitored)
        model = PPO.load(args.resume, env=norm, device="cpu", tensorboard_log=tb)
        return model, norm
    return new_model(args, monitored, tb)


def new_model(
    args: Args, venv: VecEnv, tensorboard_log: str | None = None
) -> tuple[PPO, VecNormalize]:
    """A fresh PPO with `args.ppo` on `venv` under a fresh VecNormalize."""
    norm = VecNormalize(venv, gamma=args.ppo.gamma)
    ppo = dataclasses.asdict(args.ppo)
    policy_kwargs = {"net_arch": list(ppo.pop("net_arch")), "log_std_init": ppo.pop("log_std_init")}
    modulation_log_std = ppo.pop("log_std_init_modulation")
    if ppo.pop("anneal_lr"):
        ppo["learning_rate"] = annealed_rate(ppo["learning_rate"], 1.0)
    model = PPO(
        "MlpPolicy",
        norm,
        policy_kwargs=policy_kwargs,
        tensorboard_log=tensorboard_log,
        seed=args.seed,
        device="cpu",
        verbose=0,
        **ppo,
    )
    if modulation_log_std is not None:
        start_modulation_noise_at(model, modulation_log_std)
    return model, norm


def start_modulation_noise_at(model: PPO, log_std: float) -> None:
    """Sets the log std of the actions after the 18 joints', the gait modulation's."""
    assert isinstance(model.action_space, spaces.Box), "continuous actions"
    dim = model.action_space.shape[0]
    if dim <= ACTION_DIM:
        raise SystemExit(
            f"log_std_init_modulation needs task.action.modulation.enabled: the task has "
            f"{dim} actions, the joints' alone"
        )
    with torch.no_grad():
        # A vector of one log std per action; with gSDE, a matrix [features, actions].
        model.policy.log_std[..., ACTION_DIM:] = log_std


def train(args: Args) -> dict[str, Any]:
    learning_stages(args, 0)  # a [finish] switch inside a rollout is refused before anything runs
    torch.set_num_threads(args.torch_threads)
    out = args.runs / str(args.name)
    out.mkdir(parents=True, exist_ok=True)
    venv = make_venv(args, args.num_envs, args.seeds.training_env_seed(args.seed, args.num_envs))
    model, norm = build_model(args, venv, out)
    comparison = GaitComparison(args, out)
    pretrained = None
    if args.pretrain.reference is not None and args.resume is None:
        fit_threads = args.update_threads or args.torch_threads
        pretrained = clone_reference(model, norm, args.pretrain, args.seed, fit_threads)
        pretrained["eval"] = comparison.start_from_clone(model, norm, pretrained["wall_s"])
    checkpoints = CheckpointCallback(
        save_freq=max(args.checkpoint.every_steps // args.num_envs, 1),
        save_path=str(out / "checkpoints"),
        name_prefix="ppo",
        save_vecnormalize=True,
    )
    threads = UpdateThreads(args.torch_threads, args.update_threads or args.torch_threads)
    callbacks = CallbackList([checkpoints, comparison, threads, CurriculumLevel()])
    remaining = args.total_timesteps - model.num_timesteps
    print(f"run {out}: {args.task}, {remaining:,} steps to go, gait return {comparison.gait}")
    start = time.perf_counter()
    for i, (until, finishing) in enumerate(learning_stages(args, model.num_timesteps)):
        if finishing:
            venv, norm = finish_on(args, model, norm, venv)
            comparison.candidates_from_now_on(model)  # best_model.zip: a finished policy
            print(f"from {model.num_timesteps:,} steps on: [finish.env] {args.finish.env}")
        if args.ppo.anneal_lr:
            model.lr_schedule = annealed_rate(args.ppo.learning_rate, until / args.total_timesteps)
        model.learn(
            until - model.num_timesteps,
            callback=callbacks,
            progress_bar=args.progress_bar,
            reset_num_timesteps=i == 0 and args.resume is None,
            tb_log_name="ppo",
        )
    wall_s = time.perf_counter() - start
    model.save(out / "model.zip")
    norm.save(str(out / "vecnormalize.pkl"))
    final = comparison.evaluate()
    summary = {
        "command": command_line(),
        "args": json.loads(json.dumps(dataclasses.asdict(args), default=str)),
        "timesteps": model.num_timesteps,
        "wall_s": wall_s,
        "fps": remaining / wall_s,
        "torch_threads": args.torch_threads,
        "update_threads": threads.update,
        "final": final,
        "gait": comparison.gait,
        "pretrain": pretrained,
        "history": comparison.history,
    }
    (out / "train.json").write_text(json.dumps(summary, indent=2))
    plot_curve({"residual PPO": comparison.history}, comparison.gait, out / "curve.png")
    venv.close()
    comparison.env.close()
    print(f"done: {model.num_timesteps:,} steps in {wall_s / 60:.1f} min: {out / 'model.zip'}")
    return summary


def main() -> None:
    train(parse_args(sys.argv[1:]))


if __name__ == "__main__":
    main()
