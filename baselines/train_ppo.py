"""Train a residual gait policy with Stable-Baselines3 PPO on two cores.

The policy adds a residual to the paper's analytic gait (the task's action
mode); a zero action walks the gait. Options come from
``configs/train/<task>.toml`` (``--config`` picks another file; a task
without one, such as ``turn``, trains with this script's built-in defaults),
and any option given on the command line wins over the file. A run writes, under
``runs/<name>/``:

- ``model.zip`` and ``vecnormalize.pkl``: the final policy and its observation
  statistics (load both to evaluate: ``baselines/evaluate.py``);
- ``best_model.zip`` and ``best_vecnormalize.pkl``: the best evaluation so far;
- ``checkpoints/ppo_<steps>_steps.zip`` and ``ppo_vecnormalize_<steps>_steps.pkl``;
- ``tb/``: TensorBoard logs (``rollout/``, ``train/``, ``time/fps`` and the
  evaluation's ``eval/return``, ``eval/success_rate``, ``eval/gait_return``...);
- ``train.json``: the options, steps, wall time and every periodic evaluation;
- ``curve.png``: the periodic evaluation's success rate and return against
  training wall minutes, the gait's beside them.

Usage::

    python baselines/train_ppo.py --task straight             # configs/train/straight.toml
    python baselines/train_ppo.py --config configs/train/stairs_hard.toml --name stairs
    python baselines/train_ppo.py --resume runs/straight/checkpoints/ppo_500000_steps.zip
    python baselines/train_ppo.py --help                      # every option

With ``[pretrain] reference = "steering"``, the policy starts as a clone of that
scripted rule (baselines/pretrain.py: DAgger, the value function fitted too),
judged on the evaluation seeds and saved as ``checkpoints/ppo_0_steps.zip``
before PPO's first step; ``train.json``'s ``pretrain`` has what it measured.

Rayon steps the worlds on ``num_threads`` threads and torch runs the MLP on
``torch_threads`` in the rollout: on two cores, one torch thread and two rayon
threads keep both cores busy without the two pools fighting. The rollout and
the update alternate, they do not overlap, so the gradient epochs can take
``update_threads`` (both cores) while rayon's threads sleep.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
import tyro
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from hexapod_gym import ACTION_DIM
from hexapod_gym.sb3 import HexapodVecEnv
from pretrain import PretrainArgs, clone_reference

CONFIGS = Path(__file__).resolve().parent.parent / "configs" / "train"


@dataclass
class PPOArgs:
    """stable_baselines3.PPO hyperparameters (``net_arch``, ``log_std_init``: policy_kwargs).

    ``log_std_init_modulation``, when set, starts the gait modulation's 4 actions
    (the last 4 with ``task.action.modulation.enabled``) at their own log std: the
    environment's lag on the factors averages their noise away (a 0.5 s time
    constant keeps a fifth of a step's std), so they need more than the joints.
    """

    learning_rate: float = 3e-4
    n_steps: int = 256
    batch_size: int = 1024
    n_epochs: int = 5
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    net_arch: tuple[int, ...] = (128, 128)
    log_std_init: float = -1.0
    log_std_init_modulation: float | None = None
    use_sde: bool = False
    sde_sample_freq: int = -1
    target_kl: float | None = None
    """stop an update's epochs once the approximate KL to the rollout's policy passes
    1.5 x this (SB3's early stop; None: every epoch runs)."""
    anneal_lr: bool = False
    """the learning rate falls linearly from learning_rate to 0 over the run (cleanrl's
    anneal_lr): the last updates move the policy less, so its last checkpoints differ less."""


@dataclass
class EvalArgs:
    """The periodic evaluation: deterministic policy and analytic gait on the same seeds."""

    every_steps: int = 250_000
    episodes: int = 8
    """the selection set's first seeds ([seeds] selection) the policy is judged on."""
    select: str = "return"
    """what makes best_model.zip: "return", or "success" (success rate, then return)."""
    env: tyro.conf.Suppress[dict[str, Any]] = field(default_factory=dict)
    """overrides on top of [env] for the evaluation only ([eval.env]): the episodes the
    policy is judged on, when training draws from a wider range (a curriculum)."""


#: Environment seeds between two training seeds' sets: training seed s steps environments
#: ``seeds.training + s * TRAINING_SEED_STRIDE + i`` (i < num_envs), so no two training
#: seeds share an environment (with ``seed + i`` seeds 0, 1 and 2 shared 62 of 64).
TRAINING_SEED_STRIDE = 1_000
#: Training seeds 0-99; each other set spans this many seeds from its first.
TRAINING_SEEDS = 100
SET_SPAN = 10_000


@dataclass
class SeedArgs:
    """Disjoint sets of environment seeds, each named by its first: a set's episode k is
    the first episode of an environment seeded with ``first + k``."""

    training: int = 100_000
    """training seed s steps environments training + 1000 s + i (seeds 0-99)."""
    selection: int = 1_000_000
    """the periodic evaluation that picks best_model.zip ([eval] episodes of them)."""
    design: int = 50_000
    """for choosing a change (a recipe's setting, a rule's variant): evaluate.py --seeds design."""
    held_out: int = 10_000
    """the final report only: evaluate.py's default (100 of them), never to choose a change."""

    def spans(self) -> dict[str, range]:
        """Each set's seeds."""
        return {
            "training": range(self.training, self.training + TRAINING_SEEDS * TRAINING_SEED_STRIDE),
            "selection": range(self.selection, self.selection + SET_SPAN),
            "design": range(self.design, self.design + SET_SPAN),
            "held_out": range(self.held_out, self.held_out + SET_SPAN),
        }

    def check(self) -> None:
        """Refuses sets that overlap, naming both and where."""
        spans = sorted(self.spans().items(), key=lambda item: item[1].start)
        for (a, first), (b, second) in itertools.pairwise(spans):
            if first.stop > second.start:
                raise SystemExit(
                    f"[seeds] {a} ({first.start}-{first.stop - 1}) and {b} "
                    f"({second.start}-{second.stop - 1}) overlap: the sets must be disjoint"
                )

    def training_env_seed(self, seed: int, num_envs: int) -> int:
        """The first environment seed of training seed `seed`."""
        if not 0 <= seed < TRAINING_SEEDS:
            raise SystemExit(f"seed must be in [0, {TRAINING_SEEDS}), got {seed}")
        if num_envs > TRAINING_SEED_STRIDE:
            raise SystemExit(f"num_envs must be at most {TRAINING_SEED_STRIDE}, got {num_envs}")
        return self.training + seed * TRAINING_SEED_STRIDE


@dataclass
class CheckpointArgs:
    every_steps: int = 250_000


@dataclass
class Args:
    """Residual PPO on a hexapod_gym task; defaults from ``configs/train/<task>.toml``."""

    task: str = "straight"
    """a shipped task's name (one of hexapod_gym.TASKS)."""
    config: Path | None = None
    """the TOML of defaults (default: configs/train/<task>.toml)."""
    name: str | None = None
    """the run's folder under --runs (default: the config file's name)."""
    runs: Path = Path("runs")
    total_timesteps: int = 1_500_000
    seed: int = 0
    num_envs: int = 16
    num_threads: int = 2
    """rayon threads stepping the environments."""
    torch_threads: int = 1
    """torch threads in the rollout (policy inference, beside rayon's threads)."""
    update_threads: int | None = None
    """torch threads in the gradient epochs, when rayon is idle (default: torch_threads)."""
    env: tyro.conf.Suppress[dict[str, Any]] = field(default_factory=dict)
    """the task's keyword arguments (knobs by name, other keys by full dotted path): the
    file's [env] table only."""
    ppo: PPOArgs = field(default_factory=PPOArgs)
    eval: EvalArgs = field(default_factory=EvalArgs)
    seeds: SeedArgs = field(default_factory=SeedArgs)
    checkpoint: CheckpointArgs = field(default_factory=CheckpointArgs)
    pretrain: PretrainArgs = field(default_factory=PretrainArgs)
    resume: Path | None = None
    """a checkpoint .zip to continue from (its ppo_vecnormalize_<steps>_steps.pkl beside it;
    [pretrain] is then skipped: the checkpoint has it)."""
    progress_bar: bool = True
    tensorboard: bool = True


def config_path(task: str, config: Path | None) -> Path:
    return config if config is not None else CONFIGS / f"{task}.toml"


def load_config(path: Path) -> dict[str, Any]:
    """The TOML file as Args fields; a key that is not an option is an error."""
    with path.open("rb") as f:
        data = tomllib.load(f)
    known = {f.name: f for f in dataclasses.fields(Args)}
    sections = {
        "ppo": PPOArgs,
        "eval": EvalArgs,
        "seeds": SeedArgs,
        "checkpoint": CheckpointArgs,
        "pretrain": PretrainArgs,
    }
    for key, value in data.items():
        if key not in known:
            raise SystemExit(f"{path}: unknown key {key!r}; options: {', '.join(known)}")
        if key in sections:
            names = {f.name for f in dataclasses.fields(sections[key])}
            unknown = set(value) - names
            if unknown:
                raise SystemExit(f"{path}: unknown key(s) {sorted(unknown)} in [{key}]")
            data[key] = sections[key](**value)
    if isinstance(data.get("ppo"), PPOArgs):
        data["ppo"].net_arch = tuple(data["ppo"].net_arch)
    return data


def task_defaults(task: str, config: Path | None) -> tuple[Args, Path | None]:
    """The options of ``config``, else of configs/train/<task>.toml, else Args' own.

    Only some tasks have a file (straight, stairs_hard); the others train with
    this script's built-in defaults, which a note on stderr says.
    """
    path = config_path(task, config)
    if path.exists():
        return Args(**load_config(path)), path
    if config is not None:
        raise SystemExit(f"--config {path}: no such file")
    print(
        f"note: no {path}: {task!r} uses train_ppo.py's built-in defaults (see --help) "
        "and the task's own episodes",
        file=sys.stderr,
    )
    return Args(task=task), None


def parse_args(argv: list[str]) -> Args:
    """Args from the config file (chosen by --task / --config), then the command line."""
    peek = argparse.ArgumentParser(add_help=False)
    peek.add_argument("--task", default=Args.task)
    peek.add_argument("--config", type=Path, default=None)
    known, _ = peek.parse_known_args(argv)
    defaults, path = task_defaults(known.task, known.config)
    args = tyro.cli(Args, default=defaults, args=argv)
    args.config = path
    args.seeds.check()
    if args.name is None:
        args.name = config_path(known.task, known.config).stem
    return args


def make_venv(args: Args, num_envs: int, seed: int, evaluation: bool = False) -> HexapodVecEnv:
    """The training episodes ([env]), or with `evaluation` the judged ones ([env] + [eval.env])."""
    overrides = eval_overrides(args) if evaluation else args.env
    return HexapodVecEnv(
        num_envs=num_envs, task=args.task, seed=seed, num_threads=args.num_threads, **overrides
    )


#: What every evaluation is, whatever training used: the task's whole ranges (a
#: training curriculum is off) and every episode from the plan's start (t = 0).
EVALUATION_OVERRIDES = {"task.curriculum.enabled": False, "task.start.along_plan": False}


def eval_overrides(args: Args) -> dict[str, Any]:
    """The evaluation's task overrides: [env], [eval.env] on top, EVALUATION_OVERRIDES last."""
    return {**args.env, **args.eval.env, **EVALUATION_OVERRIDES}


def first_episodes(venv: Any, policy: PPO | None, seed: int) -> dict[str, float]:
    """Mean return, success and distance of each environment's first episode from `seed`.

    `policy` None is the analytic gait (zero residual). The return is the
    task's reward, undiscounted and unnormalised.
    """
    base = venv.unwrapped if hasattr(venv, "unwrapped") else venv
    base.seed(seed)
    obs = venv.reset()
    n = base.num_envs
    returns, ended = np.zeros(n), np.zeros(n, dtype=bool)
    success, distance = np.zeros(n), np.zeros(n)
    zeros = np.zeros((n, *base.action_space.shape), dtype=np.float32)
    while not ended.all():
        action = zeros if policy is None else policy.predict(obs, deterministic=True)[0]
        obs, reward, done, infos = venv.step(action)
        raw = venv.get_original_reward() if isinstance(venv, VecNormalize) else reward
        returns += np.where(ended, 0.0, raw)
        for i in np.flatnonzero(done & ~ended):
            success[i], distance[i] = infos[i]["success"], infos[i]["distance"]
        ended |= done
    return {
        "return": float(returns.mean()),
        "return_std": float(returns.std()),
        "success_rate": float(success.mean()),
        "distance_m": float(distance.mean()),
    }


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
        self.start = time.perf_counter()
        self.wall_before_s = 0.0  # time spent before learn(): the clone's (pretrain.py)
        self.history: list[dict[str, float]] = []
        eval_base = make_venv(args, args.eval.episodes, args.seeds.selection, evaluation=True)
        self.gait = first_episodes(eval_base, None, args.seeds.selection)
        self.venv = VecNormalize(eval_base, training=False, norm_reward=False)

    def _on_training_start(self) -> None:
        self.start = time.perf_counter()  # wall minutes of learn(), as train.json's wall_s

    def _on_step(self) -> bool:
        if self.n_calls % self.every == 0:
            self.evaluate()
        # Stop at the budget, not at the end of the rollout it falls in: a run of N steps
        # is then the first N steps of any longer run of the same seed, and its policy
        # the one a longer run saved at N (checkpoints/ppo_<N>_steps.zip).
        return self.num_timesteps < self.args.total_timesteps

    def evaluate(self) -> dict[str, float]:
        train_norm = self.model.get_vec_normalize_env()
        assert train_norm is not None, "training runs under VecNormalize"
        result = self.judge(self.model, train_norm, self.num_timesteps)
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
        self.keep_if_best(self.model, train_norm, result)
        return result

    def judge(self, model: PPO, norm: VecNormalize, timesteps: int) -> dict[str, float]:
        """`model` on the evaluation seeds, under `norm`'s observation statistics."""
        self.venv.obs_rms = norm.obs_rms.copy()
        result = first_episodes(self.venv, model, self.args.seeds.selection)
        result["timesteps"] = timesteps
        result["wall_s"] = self.wall_before_s
        self.history.append(result)
        return result

    def keep_if_best(self, model: PPO, norm: VecNormalize, result: dict[str, float]) -> None:
        score = (result["return"],)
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
    left.legend(loc="lower right", fontsize="small")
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


def vecnormalize_beside(checkpoint: Path) -> Path:
    """The observation statistics saved with ``checkpoint``.

    ``best_vecnormalize.pkl`` for ``best_model.zip``, ``vecnormalize.pkl`` for
    ``model.zip`` (this script's), ``ppo_vecnormalize_<steps>_steps.pkl`` for
    ``ppo_<steps>_steps.zip`` (CheckpointCallback's).
    """
    if checkpoint.stem in ("model", "best_model"):
        return checkpoint.with_name(checkpoint.stem.replace("model", "vecnormalize") + ".pkl")
    prefix, _, rest = checkpoint.stem.partition("_")
    return checkpoint.with_name(f"{prefix}_vecnormalize_{rest}.pkl")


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
        start = ppo["learning_rate"]
        ppo["learning_rate"] = lambda progress_remaining: start * progress_remaining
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
    remaining = args.total_timesteps - model.num_timesteps
    print(f"run {out}: {args.task}, {remaining:,} steps to go, gait return {comparison.gait}")
    start = time.perf_counter()
    model.learn(
        remaining,
        callback=CallbackList([checkpoints, comparison, threads, CurriculumLevel()]),
        progress_bar=args.progress_bar,
        reset_num_timesteps=args.resume is None,
        tb_log_name="ppo",
    )
    wall_s = time.perf_counter() - start
    model.save(out / "model.zip")
    norm.save(str(out / "vecnormalize.pkl"))
    final = comparison.evaluate()
    summary = {
        "command": " ".join(["python", *sys.argv]),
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
    comparison.venv.close()
    print(f"done: {model.num_timesteps:,} steps in {wall_s / 60:.1f} min: {out / 'model.zip'}")
    return summary


def main() -> None:
    train(parse_args(sys.argv[1:]))


if __name__ == "__main__":
    main()
