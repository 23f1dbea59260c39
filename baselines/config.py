"""The training-config schema: ``configs/train/<recipe>.toml`` as typed dataclasses.

One schema for every job. A recipe's top-level keys are :class:`TrainArgs`' fields,
its tables are their sections (``[ppo]`` :class:`PPOArgs`, ``[eval]``
:class:`EvalArgs`, ``[seeds]`` :class:`SeedArgs`, ``[checkpoint]``
:class:`CheckpointArgs`, ``[pretrain]`` :class:`PretrainArgs`, ``[finish]``
:class:`FinishArgs`), and ``[env]`` holds
the task's keyword arguments. A key that is none of these is an error. The same
dataclasses are ``baselines.train.ppo``'s command line (``--ppo.n-steps`` is
``[ppo] n_steps``): the command line wins over the file.

Which episodes a recipe means, in one place:

- :meth:`TrainArgs.training_env`: training's, the ``[env]`` table (from
  ``[finish] from_steps`` on, ``[finish.env]`` on top);
- :meth:`TrainArgs.judged_env`: the judged ones (the periodic evaluation,
  ``baselines.evaluate.policy``, ``baselines.train.rllib``'s final report):
  ``[env]``, then ``[eval.env]`` on top, then what the caller adds, then
  :data:`EVALUATION_OVERRIDES` last.

``--task NAME`` finds its recipe by :func:`find_recipe`'s rule: a recipe's name (its
file's stem, ``--task stairs_hard``) first; else a task's only recipe
(``--task straight_random``: ``straight_random.toml`` is a stem too); a task that
several recipes train is refused with their names (``--task stairs``); a task that
none trains (``turn``, ``course``) trains on :class:`TrainArgs`' own defaults.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tyro

from hexapod_gym import TASKS

#: The repository's root and its training recipes.
ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs" / "train"

#: What every evaluation is, whatever training used: the task's whole ranges (a
#: training curriculum is off), every episode from the plan's start (t = 0), and one
#: physics step (the robot's, or ``baselines.evaluate.policy --physics-dt``'s), not a
#: draw per episode.
EVALUATION_OVERRIDES: dict[str, Any] = {
    "task.curriculum.enabled": False,
    "task.start.along_plan": False,
    "task.randomization.physics_dt_s": [],
}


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
    """the learning rate falls linearly from learning_rate to 0 over the run, a [finish]
    included (cleanrl's anneal_lr): the last updates move the policy less, so its last
    checkpoints differ less."""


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
    """for choosing a change (a recipe's setting, a rule's variant): --seeds design."""
    held_out: int = 10_000
    """the final report only: the evaluation's default (100 of them), never to choose a change."""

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
    """Checkpoints (model and VecNormalize statistics, for --resume)."""

    every_steps: int = 250_000


@dataclass
class PretrainArgs:
    """``[pretrain]``: clone a scripted reference before PPO (off unless ``reference`` is set)."""

    reference: str | None = None
    """a scripted rule of baselines/references.py ("steering", "course", ...); None: PPO
    from scratch."""
    rounds: int = 3
    """walks to record: the reference's, then the clone's (DAgger), each fitted after."""
    steps_per_round: int = 600
    """steps of each environment in a round (600: one 24 s straight episode)."""
    noise: float = 0.1
    """std of the Gaussian noise on the walker's actions (the labels stay clean)."""
    epochs: int = 20
    """passes over the recorded data after each round."""
    batch_size: int = 1024
    learning_rate: float = 1e-3


@dataclass
class FinishArgs:
    """``[finish]``: the last steps of training on other episodes (off unless ``from_steps``)."""

    from_steps: int | None = None
    """from this many env steps on (a whole number of rollouts), training's environments
    are rebuilt with [finish.env] on top of [env]; the observation statistics carry over,
    and so do their curriculum levels unless ``restart_curriculum``. best_model.zip is
    chosen among the evaluations of a policy updated from then on."""
    restart_curriculum: bool = False
    """every training environment starts the finish at the curriculum's start level and
    climbs again, so the new episodes come first on the easiest terrain (off: each keeps
    the level it had reached)."""
    env: tyro.conf.Suppress[dict[str, Any]] = field(default_factory=dict)
    """overrides on top of [env] for those last steps (a physics step drawn per episode,
    say, which costs more per step than the first steps can afford)."""


@dataclass
class TrainArgs:
    """Residual PPO on a hexapod_gym task; defaults from its recipe in ``configs/train/``."""

    task: str = "straight"
    """a task (hexapod_gym.TASKS) or a recipe of configs/train by its name: the recipe's
    options are the defaults (a task without a recipe: the defaults below)."""
    config: Path | None = None
    """the TOML of defaults (default: --task's recipe)."""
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
    finish: FinishArgs = field(default_factory=FinishArgs)
    resume: Path | None = None
    """a checkpoint .zip to continue from (its ppo_vecnormalize_<steps>_steps.pkl beside it;
    [pretrain] is then skipped: the checkpoint has it)."""
    progress_bar: bool = True
    tensorboard: bool = True

    def training_env(self, finishing: bool = False) -> dict[str, Any]:
        """The training episodes' task keywords: [env], with `finishing` [finish.env] on top."""
        return {**self.env, **(self.finish.env if finishing else {})}

    def judged_env(self, extra: dict[str, Any] | None = None) -> dict[str, Any]:
        """The judged episodes' task keywords: [env], [eval.env] on top, then `extra`,
        then :data:`EVALUATION_OVERRIDES` last."""
        return {**self.env, **self.eval.env, **(extra or {}), **EVALUATION_OVERRIDES}


#: The tables of a recipe and their sections.
SECTIONS: dict[str, type] = {
    "ppo": PPOArgs,
    "eval": EvalArgs,
    "seeds": SeedArgs,
    "checkpoint": CheckpointArgs,
    "pretrain": PretrainArgs,
    "finish": FinishArgs,
}


def load_config(path: Path) -> dict[str, Any]:
    """The TOML file as TrainArgs fields; a key that is not an option is an error."""
    with path.open("rb") as f:
        data = tomllib.load(f)
    known = {f.name for f in dataclasses.fields(TrainArgs)}
    for key, value in data.items():
        if key not in known:
            raise SystemExit(f"{path}: unknown key {key!r}; options: {', '.join(known)}")
        if key in SECTIONS:
            names = {f.name for f in dataclasses.fields(SECTIONS[key])}
            unknown = set(value) - names
            if unknown:
                raise SystemExit(f"{path}: unknown key(s) {sorted(unknown)} in [{key}]")
            data[key] = SECTIONS[key](**value)
    if isinstance(data.get("ppo"), PPOArgs):
        data["ppo"].net_arch = tuple(data["ppo"].net_arch)
    return data


def load(path: Path) -> TrainArgs:
    """The recipe at `path`, the fields it does not set at their defaults."""
    return TrainArgs(**load_config(path))


def recipes() -> dict[str, Path]:
    """The shipped recipes by name (their file's stem)."""
    return {path.stem: path for path in sorted(CONFIGS.glob("*.toml"))}


def find_recipe(name: str) -> Path | None:
    """The recipe ``--task NAME`` means: see the module's docs for the rule.

    Raises:
        SystemExit: NAME is neither a task nor a recipe, or several recipes train it.
    """
    shipped = recipes()
    if name in shipped:
        return shipped[name]
    if name not in TASKS:
        raise SystemExit(
            f"--task {name!r} is neither a task ({', '.join(TASKS)}) nor a recipe of "
            f"{CONFIGS.relative_to(ROOT)} ({', '.join(shipped)})"
        )
    training = [stem for stem, path in shipped.items() if load(path).task == name]
    if len(training) > 1:
        raise SystemExit(
            f"--task {name}: {len(training)} recipes train it ({', '.join(training)}): "
            "give one of them as --task, or --config FILE"
        )
    return shipped[training[0]] if training else None


def task_defaults(task: str, config: Path | None) -> tuple[TrainArgs, Path | None]:
    """The options of ``config``, else of `task`'s recipe (:func:`find_recipe`), else
    TrainArgs' own, which a note on stderr says."""
    if config is not None:
        if not config.exists():
            raise SystemExit(f"--config {config}: no such file")
        return load(config), config
    path = find_recipe(task)
    if path is not None:
        return load(path), path
    print(
        f"note: no recipe in {CONFIGS.relative_to(ROOT)} trains {task!r}: it trains on "
        "baselines.train.ppo's built-in defaults (see --help) and the task's own episodes",
        file=sys.stderr,
    )
    return TrainArgs(task=task), None


def option(argv: list[str], flag: str) -> str | None:
    """The value `argv` gives `flag` (``--flag VALUE`` or ``--flag=VALUE``), if any."""
    for i, arg in enumerate(argv):
        if arg == flag and i + 1 < len(argv):
            return argv[i + 1]
        if arg.startswith(flag + "="):
            return arg.partition("=")[2]
    return None


def parse_args(argv: list[str]) -> TrainArgs:
    """TrainArgs from the recipe (chosen by --task / --config), then the command line."""
    task = option(argv, "--task") or TrainArgs.task
    given = option(argv, "--config")
    defaults, path = task_defaults(task, None if given is None else Path(given))
    args = tyro.cli(TrainArgs, default=defaults, args=argv)
    args.config = path
    if path is not None and given is None:
        args.task = defaults.task  # --task named the recipe: its task is the file's
    args.seeds.check()
    if args.name is None:
        args.name = path.stem if path is not None else task
    return args


def task_keywords(texts: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` texts (``--env``) as task keywords: a value is JSON if it parses
    (numbers, lists, booleans), else text."""
    keywords: dict[str, Any] = {}
    for text in texts:
        key, sep, value = text.partition("=")
        if not sep or not key:
            raise SystemExit(f"--env: expected KEY=VALUE, got {text!r}")
        try:
            keywords[key] = json.loads(value)
        except json.JSONDecodeError:
            keywords[key] = value
    return keywords


# ---- a run's files ----------------------------------------------------------------------


def checkpoint_of(model: Path) -> Path:
    """A ``--model`` as a checkpoint: a run's folder means its ``best_model.zip`` (the
    best evaluated policy), else its ``model.zip`` (the last); a file is itself.

    Raises:
        SystemExit: a folder with neither.
    """
    if not model.is_dir():
        return model
    for name in ("best_model.zip", "model.zip"):
        if (model / name).exists():
            return model / name
    raise SystemExit(f"--model {model}: a folder without best_model.zip or model.zip")


def vecnormalize_beside(checkpoint: Path) -> Path:
    """The observation statistics a run saved with ``checkpoint``.

    ``best_vecnormalize.pkl`` for ``best_model.zip``, ``vecnormalize.pkl`` for
    ``model.zip`` (baselines.train.ppo's), ``ppo_vecnormalize_<steps>_steps.pkl`` for
    ``ppo_<steps>_steps.zip`` (SB3's CheckpointCallback's).
    """
    if checkpoint.stem in ("model", "best_model"):
        return checkpoint.with_name(checkpoint.stem.replace("model", "vecnormalize") + ".pkl")
    prefix, _, rest = checkpoint.stem.partition("_")
    return checkpoint.with_name(f"{prefix}_vecnormalize_{rest}.pkl")


def command_line() -> str:
    """This process's command as one types it again: ``python -m <module> ...`` for a
    module run with ``-m``, else ``python <script> ...``."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    program = ["-m", spec.name] if spec is not None else sys.argv[:1]
    return " ".join(["python", *program, *sys.argv[1:]])
