"""baselines.config (the training-config schema) and the references' reading of a task config."""

from __future__ import annotations

import numpy as np
import pytest

import hexapod_gym

pytest.importorskip("tyro")

from baselines import config, references


def test_task_finds_its_recipe_by_name_or_as_the_tasks_only_one() -> None:
    # A recipe by its name: its task is the file's, the run is named after it.
    hard = config.parse_args(["--task", "stairs_hard"])
    assert (hard.task, hard.name) == ("stairs", "stairs_hard")
    assert hard.config == config.CONFIGS / "stairs_hard.toml"
    # A task with one recipe of its own name.
    assert config.find_recipe("straight_random") == config.CONFIGS / "straight_random.toml"
    # The command line still wins over the recipe.
    assert config.parse_args(["--task=stairs_hard", "--num-envs", "4"]).num_envs == 4


def test_a_task_that_several_recipes_train_is_refused_with_their_names() -> None:
    names = (
        r"\(stairs_hard, stairs_hard_10ms, stairs_hard_curriculum, stairs_hard_dt, "
        r"stairs_hard_finish_10ms, stairs_hard_modulated\)"
    )
    several = r"--task stairs: 6 recipes train it " + names
    with pytest.raises(SystemExit, match=several):
        config.parse_args(["--task", "stairs"])
    with pytest.raises(SystemExit, match=r"neither a task \(straight, .*\) nor a recipe .*stairs_"):
        config.find_recipe("stairz")


def test_every_recipe_loads_into_the_schema_and_names_a_task() -> None:
    shipped = config.recipes()
    assert "stairs_hard" in shipped and "straight" in shipped
    for name, path in shipped.items():
        recipe = config.load(path)
        assert recipe.task in hexapod_gym.TASKS, name
        assert isinstance(recipe.ppo, config.PPOArgs) and isinstance(recipe.ppo.net_arch, tuple)


def _timing(task: str, env: dict) -> tuple[float, float, int]:
    """The control period, the physics step and the episode's length in steps of `env`."""
    physics = {k: env[k] for k in ("robot.physics.dt_s", "task.action_repeat") if k in env}
    built = hexapod_gym.Config(task, physics or None)
    return built.dt, built.to_dict()["robot"]["physics"]["dt_s"], built.max_episode_steps


def test_a_finish_at_another_physics_step_keeps_the_control_period_and_the_judged_step() -> None:
    # A policy acts every action_repeat x dt; a [finish] that changed that would train its
    # last steps at another control rate than the one it is judged and deployed at.
    finished = 0
    for name, path in config.recipes().items():
        recipe = config.load(path)
        if recipe.finish.from_steps is None:
            continue
        finished += 1
        trained = _timing(recipe.task, recipe.training_env())
        finishing = _timing(recipe.task, recipe.training_env(finishing=True))
        assert finishing[0] == pytest.approx(trained[0]), name
        assert finishing[2] == trained[2], name
        assert _timing(recipe.task, recipe.judged_env()) == trained, name  # judged at [env]'s step
    assert finished >= 1  # make train's recipe has one


def test_the_judged_episodes_are_env_then_eval_env_then_the_callers_then_evaluations() -> None:
    recipe = config.TrainArgs(
        env={"a": 1, "b": 1, "task.start.along_plan": True},
        eval=config.EvalArgs(env={"b": 2}),
    )
    assert recipe.training_env() == {"a": 1, "b": 1, "task.start.along_plan": True}
    judged = recipe.judged_env({"a": 3, "task.curriculum.enabled": True})
    assert judged == {"a": 3, "b": 2, **config.EVALUATION_OVERRIDES}
    assert recipe.env == {"a": 1, "b": 1, "task.start.along_plan": True}  # not modified


def test_option_reads_both_spellings() -> None:
    assert config.option(["--x", "1", "--task", "turn"], "--task") == "turn"
    assert config.option(["--task=turn"], "--task") == "turn"
    assert config.option(["--task"], "--task") is None
    assert config.option(["--tasks", "a"], "--task") is None


def test_the_references_read_the_gaits_speed_and_the_bounds_from_the_tasks_config() -> None:
    gait = references.GaitModulation.of(hexapod_gym.Config("straight_random"))
    assert gait.speed_m_s == 0.095 / 2.0  # S / Ts: 47.5 mm/s
    assert (gait.stride, gait.period, gait.turn) == ((0.5, 1.5), (0.5, 2.0), 0.5)
    wider = hexapod_gym.Config(
        "straight_random", {"task.action.modulation.period_scale": [0.25, 2.0]}
    )
    assert references.GaitModulation.of(wider).period == (0.25, 2.0)
    # The core's map inverted: -1 and +1 at the bounds, 0 at x1, linear on each side.
    factors = np.array([0.25, 0.625, 1.0, 1.5, 2.0])
    assert references.action_for(factors, (0.25, 2.0)).tolist() == [-1.0, -0.5, 0.0, 0.5, 1.0]


#: Every tool of the package (python -m baselines.<job>.<tool>) and its options' dataclass.
TOOLS = [
    "train.ppo_vector",
    "train.curves",
    "evaluate.policy",
    "evaluate.gait",
    "evaluate.plan_mpc",
    "evaluate.frames",
    "evaluate.screenshot",
    "diagnose.reward_terms",
    "diagnose.action_noise",
    "bench.faces",
    "bench.peers",
    "bench.ppo",
    "bench.viewer",
]


@pytest.mark.parametrize("tool", TOOLS)
def test_every_tool_takes_its_options_through_tyro(tool: str, capsys) -> None:
    import importlib

    import tyro

    module = importlib.import_module(f"baselines.{tool}")
    with pytest.raises(SystemExit) as ended:
        tyro.cli(module.Args, args=["--help"])
    assert ended.value.code == 0
    assert "--help" in capsys.readouterr().out
    assert module.__doc__ and "python -m baselines." in module.__doc__, tool


def test_training_takes_its_options_through_tyro(capsys) -> None:
    with pytest.raises(SystemExit) as ended:
        config.parse_args(["--task", "straight", "--help"])
    assert ended.value.code == 0 and "--ppo.n-steps" in capsys.readouterr().out
