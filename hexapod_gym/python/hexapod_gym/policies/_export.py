"""Export an SB3 PPO run to the numpy policy format (needs Stable-Baselines3 and torch).

Imported by :func:`hexapod_gym.policies.export` only when it is called, so that
loading and running a policy needs numpy alone.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import os
import pickle
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.spaces import Box
from numpy.typing import NDArray

import hexapod_gym
from hexapod_gym import Config
from hexapod_gym.policies import (
    _NAME,
    ACTIVATIONS,
    FORMAT,
    JUDGED_OVERRIDES,
    Policy,
    Report,
    load,
)
from hexapod_gym.registration import ENV_IDS

try:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.distributions import (
        DiagGaussianDistribution,
        StateDependentNoiseDistribution,
    )
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.torch_layers import FlattenExtractor
    from stable_baselines3.common.vec_env import VecNormalize
except ImportError as e:  # pragma: no cover - exercised only without SB3
    raise ImportError(
        "hexapod_gym.policies.export needs Stable-Baselines3: pip install 'hexapod_gym[sb3]' "
        "(loading and running a policy does not)"
    ) from e

#: The largest difference allowed between the numpy policy's action and SB3's.
TOLERANCE = 1e-5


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
    """Writes an SB3 PPO ``MlpPolicy`` run as ``<out>.npz`` and ``<out>.json``, and loads it.

    The task, its keyword arguments, the training config and seed come from the
    run's ``train.json`` (`baselines.train.ppo` writes it beside the model);
    ``env_kwargs`` is its ``args.env`` with ``args.eval.env`` on top and
    :data:`~hexapod_gym.policies.JUDGED_OVERRIDES` last. Before writing, the
    numpy policy is checked against ``model.predict(VecNormalize.normalize_obs(obs),
    deterministic=True)`` on ``check_observations`` observations drawn from the
    normalisation's statistics. The files are the same bytes for the same inputs.

    Args:
        model_zip: the PPO model (``best_model.zip``).
        vecnormalize_pkl: its ``VecNormalize`` statistics (``best_vecnormalize.pkl``),
            or None if it trained without. A pickle runs code when read: give
            only files you made.
        out: the files' path without suffix; its name is the policy's
            (``hexapod_gym/python/hexapod_gym/policies/data/stairs_hard``).
        commit: the git commit the run trained at (``train.json`` does not hold it).
        report: the held-out evaluation the policy ships with: `baselines.evaluate.policy`'s
            ``evaluate.json``, a :class:`~hexapod_gym.policies.Report`, or a mapping of
            its fields.
        train_json: the run's ``train.json`` (default: beside ``model_zip``).
        report_policy: which policy of ``evaluate.json`` is this one (needed only if
            it evaluated several models).
        report_source: where the report is written (a document and section), kept
            in the metadata (an ``evaluate.json``'s command is kept too).
        notes: a line on how this policy was picked, kept in the metadata.
        check_observations: how many observations the numpy policy is checked on.

    Raises:
        ValueError: a model or statistics this format cannot hold (another policy
            class, activation, feature extractor, squashed actions), files that
            disagree (observation sizes, task, physics), or a numpy policy that
            differs from SB3's by more than ``TOLERANCE``.
    """
    stem = Path(out)
    if stem.suffix in (".npz", ".json"):
        stem = stem.with_suffix("")
    name = stem.name
    if not _NAME.fullmatch(name):
        raise ValueError(f"policy name {name!r}: use lowercase letters, digits and _")
    model_path = Path(model_zip)
    run = json.loads(Path(train_json or model_path.with_name("train.json")).read_text())
    args = run["args"]
    task = args["task"]
    env_kwargs = {**args["env"], **args.get("eval", {}).get("env", {}), **JUDGED_OVERRIDES}
    config = Config(task, env_kwargs)

    model = PPO.load(model_path, device="cpu")
    policy = model.policy
    _check_policy(policy)
    norm = _load_normalization(vecnormalize_pkl)
    observation_space, action_space = model.observation_space, model.action_space
    if not isinstance(observation_space, Box) or not isinstance(action_space, Box):
        raise ValueError(f"{model_path}: spaces {observation_space}, {action_space}: not Boxes")
    obs_dim, action_dim = int(observation_space.shape[0]), int(action_space.shape[0])
    if config.obs_dim != obs_dim or config.action_dim != action_dim:
        raise ValueError(
            f"{model_path}: observation {obs_dim} and action {action_dim}; the {task} task "
            f"with train.json's env gives {config.obs_dim} and {config.action_dim}"
        )

    arrays: dict[str, NDArray[Any]] = {}
    layers = [m for m in policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    for i, layer in enumerate(layers):
        arrays[f"pi_{i}_weight"] = _numpy(layer.weight)
        arrays[f"pi_{i}_bias"] = _numpy(layer.bias)
    arrays["action_weight"] = _numpy(policy.action_net.weight)
    arrays["action_bias"] = _numpy(policy.action_net.bias)
    arrays["action_low"] = np.asarray(action_space.low, np.float32)
    arrays["action_high"] = np.asarray(action_space.high, np.float32)
    normalization = None
    if norm is not None:
        rms = _statistics(norm)
        if rms.mean.shape != (obs_dim,):
            raise ValueError(
                f"{vecnormalize_pkl}: statistics of shape {rms.mean.shape}, "
                f"the model's observation is ({obs_dim},)"
            )
        arrays["obs_mean"] = np.asarray(rms.mean, np.float64)
        arrays["obs_var"] = np.asarray(rms.var, np.float64)
        normalization = {
            "clip_obs": float(norm.clip_obs),
            "epsilon": float(norm.epsilon),
            "count": float(rms.count),
        }
    npz = _npz_bytes(arrays)

    training = {
        "config": args.get("config"),
        "commit": commit,
        "seed": args["seed"],
        "command": run.get("command"),
        "timesteps": int(model.num_timesteps),
        "run_timesteps": run.get("timesteps"),
        "wall_s": run.get("wall_s"),
        "env": args["env"],
        "model": {"file": model_path.name, "sha256": _sha256(model_path.read_bytes())},
        "vecnormalize": None
        if vecnormalize_pkl is None
        else {
            "file": Path(vecnormalize_pkl).name,
            "sha256": _sha256(Path(vecnormalize_pkl).read_bytes()),
        },
        "stable_baselines3": _sb3_version(model_path),
    }
    metadata: dict[str, Any] = {
        "format": FORMAT,
        "name": name,
        "task": task,
        "env_id": ENV_IDS[task],
        "package_version": hexapod_gym.__version__,
        "env_kwargs": env_kwargs,
        "observation": {
            "dim": obs_dim,
            "groups": [[n, int(s), int(e)] for n, s, e, _ in config.obs_groups],
        },
        "action": {"dim": action_dim},
        "network": {
            "algorithm": "PPO",
            "pi": [int(layer.out_features) for layer in layers],
            "activation": policy.activation_fn.__name__,
            "output": "action_net(latent_pi), clipped to the action Box (the Gaussian's mean)",
        },
        "normalization": normalization,
        "training": training,
        "report": _report(report, task, config, report_policy, report_source),
        "notes": notes,
        "npz_sha256": _sha256(npz),
    }
    shipped = Policy(metadata, _read_npz(npz))
    _check_against_sb3(shipped, model, norm, check_observations)
    stem.parent.mkdir(parents=True, exist_ok=True)
    stem.with_suffix(".npz").write_bytes(npz)
    stem.with_suffix(".json").write_text(_dumps(metadata) + "\n")
    return load(stem.with_suffix(".json"))


def _check_policy(policy: Any) -> None:
    """Refuses what the numpy forward pass would not reproduce."""
    problems = []
    if type(policy) is not ActorCriticPolicy:
        problems.append(f"policy class {type(policy).__name__} (MlpPolicy's is ActorCriticPolicy)")
    if not isinstance(policy.features_extractor, FlattenExtractor):
        problems.append(f"features extractor {type(policy.features_extractor).__name__}")
    if policy.squash_output:
        problems.append("squashed actions (gSDE's squash_output)")
    if not isinstance(
        policy.action_dist, DiagGaussianDistribution | StateDependentNoiseDistribution
    ):
        problems.append(f"action distribution {type(policy.action_dist).__name__}")
    if policy.activation_fn.__name__ not in ACTIVATIONS:
        problems.append(f"activation {policy.activation_fn.__name__}")
    for module in policy.mlp_extractor.policy_net:
        if not isinstance(module, torch.nn.Linear | policy.activation_fn):
            problems.append(f"a {type(module).__name__} layer in the policy net")
    if problems:
        raise ValueError(
            "this policy format holds an SB3 MlpPolicy (Linear layers and one of "
            f"{sorted(ACTIVATIONS)}, Gaussian actions); this model has: {'; '.join(problems)}"
        )


def _load_normalization(path: str | os.PathLike[str] | None) -> VecNormalize | None:
    if path is None:
        return None
    with Path(path).open("rb") as f:
        norm = pickle.load(f)  # what VecNormalize.load does, without an env to attach
    if not isinstance(norm, VecNormalize):
        raise ValueError(f"{path}: a {type(norm).__name__}, not a VecNormalize")
    if not norm.norm_obs or isinstance(norm.obs_rms, dict):
        raise ValueError(f"{path}: it does not normalise one Box observation (norm_obs)")
    return norm


def _statistics(norm: VecNormalize) -> RunningMeanStd:
    """The observation's running mean and variance (one Box: checked on loading)."""
    rms = norm.obs_rms
    if not isinstance(rms, RunningMeanStd):
        raise ValueError(f"the VecNormalize holds statistics per key ({sorted(rms)}), not one")
    return rms


def _report(
    report: str | os.PathLike[str] | Report | Mapping[str, Any],
    task: str,
    config: Config,
    policy: str | None,
    source: str | None,
) -> dict[str, Any]:
    """The report as JSON-ready fields; from an ``evaluate.json``, checked against the run."""
    if isinstance(report, Report):
        fields = dataclasses.asdict(report)
        fields["failed_seeds"] = list(report.failed_seeds)
    elif isinstance(report, Mapping):
        fields = {"source": "", **report}
    else:
        evaluation = json.loads(Path(report).read_text())
        if evaluation["task"] != task:
            raise ValueError(
                f"{report}: evaluates {evaluation['task']!r}, the run trained {task!r}"
            )
        physics = evaluation["physics"]
        trained = config.to_dict()
        if (physics["dt_s"], physics["action_repeat"]) != (
            trained["robot"]["physics"]["dt_s"],
            trained["task"]["action_repeat"],
        ):
            raise ValueError(
                f"{report}: evaluated at another physics step ({physics}): not its report"
            )
        trainedish = {k: v for k, v in evaluation["policies"].items() if k != "analytic gait"}
        trainedish = {k: v for k, v in trainedish.items() if "(scripted)" not in k}
        if policy is None and len(trainedish) != 1:
            raise ValueError(
                f"{report}: evaluates {sorted(trainedish)}; name this one (report_policy=)"
            )
        summary = trainedish[policy or next(iter(trainedish))]
        fields = {
            "success": summary["success_rate"],
            "episodes": len(summary["episodes"]),
            "first_seed": evaluation["seed"],
            "source": "",
            "command": evaluation["command"],
            "failed_seeds": [
                evaluation["seed"] + k
                for k, episode in enumerate(summary["episodes"])
                if not episode["success"]
            ],
        }
    if source is not None:
        fields["source"] = source
    try:
        Report(**fields)
    except TypeError as e:
        raise ValueError(f"report: {e} (the fields of hexapod_gym.policies.Report)") from e
    return fields


def _check_against_sb3(policy: Policy, model: PPO, norm: VecNormalize | None, count: int) -> None:
    """The numpy actions against SB3's on observations drawn from the statistics."""
    if count <= 0:
        return
    rng = np.random.default_rng(0)
    if norm is None:
        obs = rng.normal(size=(count, policy.obs_dim))
    else:
        rms = _statistics(norm)
        obs = rms.mean + np.sqrt(rms.var) * rng.normal(size=(count, policy.obs_dim))
    obs = obs.astype(np.float32)
    seen = obs if norm is None else norm.normalize_obs(obs)
    expected, _ = model.predict(seen, deterministic=True)
    error = float(np.max(np.abs(policy(obs) - expected)))
    if error > TOLERANCE:
        raise ValueError(
            f"the numpy policy differs from SB3's predict by {error:.2e} (> {TOLERANCE})"
        )


def _dumps(value: Any, indent: str = "") -> str:
    """JSON with an object's keys one per line and a list of scalars on one line."""
    inner = indent + "  "
    if isinstance(value, Mapping) and value:
        items = [f"{inner}{json.dumps(k)}: {_dumps(v, inner)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + f"\n{indent}}}"
    if isinstance(value, list | tuple) and any(isinstance(v, Mapping | list) for v in value):
        items = [f"{inner}{_dumps(v, inner)}" for v in value]
        return "[\n" + ",\n".join(items) + f"\n{indent}]"
    return json.dumps(value)


def _numpy(tensor: Any) -> NDArray[np.float32]:
    return np.asarray(tensor.detach().cpu().numpy(), np.float32)


def _npz_bytes(arrays: Mapping[str, NDArray[Any]]) -> bytes:
    """``numpy.savez_compressed``'s format, fixed timestamps: the same arrays, the same bytes."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for key, array in arrays.items():
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with archive.open(info, "w") as f:
                np.lib.format.write_array(f, np.ascontiguousarray(array), allow_pickle=False)
    return buffer.getvalue()


def _read_npz(data: bytes) -> dict[str, NDArray[Any]]:
    with np.load(io.BytesIO(data), allow_pickle=False) as arrays:
        return {key: arrays[key] for key in arrays.files}


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _sb3_version(model_zip: Path) -> str | None:
    """The Stable-Baselines3 version that saved the model (from the zip)."""
    with zipfile.ZipFile(model_zip) as archive:
        if "_stable_baselines3_version" not in archive.namelist():
            return None
        return archive.read("_stable_baselines3_version").decode().strip()
