# Results and the command: docs/RESULTS.md, "Single-file PPO on the vector env".
"""PPO in one file on ``HexapodVectorEnv``, in the style of CleanRL's ``ppo_continuous_action.py``.

The environment is hexapod_gym's native vector env, as ``gymnasium.make_vec(...,
vectorization_mode="vector_entry_point")`` returns it, in Gymnasium's default
autoreset mode, ``AutoresetMode.NEXT_STEP``, under Gymnasium's own vector wrappers.
In that mode:

- the step that ends an episode (``terminated`` or ``truncated``) returns that
  episode's *last* observation as its ``next_obs``, like any other step: there is
  no ``final_obs`` in the infos (that is SAME_STEP's);
- the next step of that environment is a *restart step*: it ignores the action,
  starts the next episode and returns its first observation, reward 0, and
  ``terminated = truncated = False``. Its (obs, action, reward) is not a
  transition of the task, so it is masked out of the loss below.

The policy is a residual on the paper's analytic gait (the task's action mode):
a zero action walks the gait, so the actor's last layer starts near zero. The
defaults are baselines/train/ppo.py's on ``configs/train/straight.toml`` (its
[env] overrides: the 10 m road, reset noise, physics randomisation; and its PPO
settings: a constant 1e-4, 16 x 256 steps, 4 minibatches, 5 epochs, [128, 128],
log std -1), for 1 M steps instead of 1.5 M. What differs from CleanRL: restart
steps are left out of the batch and cut the GAE sum, and a truncation bootstraps.

Writes, under ``runs/<run_name>/``: ``model.pt`` (the agent's weights and the
observation and reward normalisation statistics), ``tb/`` (TensorBoard:
``charts/episodic_return``, ``losses/...``, ``rewards/<term>``, ``eval/...``) and
``summary.json`` (wall time, episodes, the final mean training return, and the
held-out evaluation against the gait).

Usage::

    .venv/bin/python -m baselines.train.ppo_vector                    # Straight-v2, 1 M steps
    .venv/bin/python -m baselines.train.ppo_vector --seed 1 --name s1 # runs/s1/
    .venv/bin/python -m baselines.train.ppo_vector --help             # every option
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
import os
import random
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import tyro
from torch import nn
from torch.distributions.normal import Normal
from torch.utils.tensorboard import SummaryWriter

import hexapod_gym  # registers the hexapod_gym/* ids that make_vec makes
from baselines import rollout
from baselines.config import CONFIGS, TrainArgs, command_line, load


@dataclass
class Args:
    exp_name: str = "ppo_vector"
    """the name of this experiment (part of the run name)"""
    name: str | None = None
    """the run's folder under --runs (default: <env>__<exp_name>__<seed>__<unix time>)"""
    runs: Path = Path("runs")
    """where run folders go"""
    seed: int = 0
    """seed of the experiment: torch, numpy, and environment i's first episode (seed + i)"""
    torch_deterministic: bool = True
    """if toggled, `torch.backends.cudnn.deterministic=True`"""
    torch_threads: int = 1
    """torch threads: the MLP is small, a second thread only fights rayon for a core"""

    # Environment
    env_id: str = "hexapod_gym/Straight-v2"
    """the id of the environment"""
    env_config: Path | None = CONFIGS / "straight.toml"
    """a TOML whose [env] table overrides the task config (that of baselines/train/ppo.py)"""
    duration_s: float | None = None
    """cut every episode (training and evaluation) to this many seconds (tests)"""
    num_threads: int = 2
    """rayon threads stepping the worlds: one per core"""

    # Algorithm specific arguments
    total_timesteps: int = 1_000_000
    """total timesteps of the experiments"""
    learning_rate: float = 1e-4
    """the learning rate of the optimizer"""
    num_envs: int = 16
    """the number of parallel game environments"""
    num_steps: int = 256
    """the number of steps to run in each environment per policy rollout"""
    anneal_lr: bool = False
    """Toggle learning rate annealing for policy and value networks"""
    gamma: float = 0.99
    """the discount factor gamma"""
    gae_lambda: float = 0.95
    """the lambda for the general advantage estimation"""
    num_minibatches: int = 4
    """the number of mini-batches"""
    update_epochs: int = 5
    """the K epochs to update the policy"""
    norm_adv: bool = True
    """Toggles advantages normalization"""
    clip_coef: float = 0.2
    """the surrogate clipping coefficient"""
    clip_vloss: bool = False
    """Toggles whether or not to use a clipped loss for the value function, as per the paper."""
    ent_coef: float = 0.0
    """coefficient of the entropy"""
    vf_coef: float = 0.5
    """coefficient of the value function"""
    max_grad_norm: float = 0.5
    """the maximum norm for the gradient clipping"""
    target_kl: float | None = None
    """the target KL divergence threshold"""
    hidden: tuple[int, ...] = (128, 128)
    """hidden layers of the actor's and the critic's (separate) MLPs"""
    log_std_init: float = -1.0
    """the initial log std of the actions: std 0.37 of [-1, 1], the gait survives exploration"""

    # Held-out evaluation, as baselines/evaluate/policy.py
    eval_episodes: int = 20
    """held-out episodes, seeds eval_seed, eval_seed + 1, ... (policy and gait on the same)"""
    eval_seed: int = 10_000
    """the first held-out seed (training's are seed + i, i < num_envs)"""

    # to be filled in runtime
    batch_size: int = 0
    """the batch size (computed in runtime)"""
    minibatch_size: int = 0
    """the mini-batch size (computed in runtime; restart steps are left out of it)"""
    num_iterations: int = 0
    """the number of iterations (computed in runtime)"""


def env_overrides(args: Args) -> dict[str, Any]:
    """The task config overrides: the TOML's [env] table, then --duration-s."""
    overrides = {} if args.env_config is None else load(args.env_config).training_env()
    if args.duration_s is not None:
        overrides["duration_s"] = args.duration_s
    return overrides


def make_env(args: Args, num_envs: int) -> gym.vector.VectorEnv:
    """``num_envs`` hexapods in one native vector env (NEXT_STEP autoreset), unwrapped."""
    return gym.make_vec(
        args.env_id,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        num_threads=args.num_threads,
        **env_overrides(args),
    )


def wrap(envs: gym.vector.VectorEnv, gamma: float) -> gym.vector.VectorEnv:
    """CleanRL's wrappers, in its order, as Gymnasium's vector wrappers (they need NEXT_STEP)."""
    # Innermost, so that infos["episode"] holds the raw, unnormalised return.
    envs = gym.wrappers.vector.RecordEpisodeStatistics(envs)
    envs = gym.wrappers.vector.ClipAction(envs)
    envs = gym.wrappers.vector.NormalizeObservation(envs)
    envs = gym.wrappers.vector.TransformObservation(
        envs, lambda obs: np.clip(np.asarray(obs), -10, 10)
    )
    # Gymnasium's NormalizeReward resets its running return on `terminated` only; on a
    # truncation it decays on through the restart step (reward 0). That only blurs the
    # scale estimate a little: the rewards are divided by a std, never shifted.
    envs = gym.wrappers.vector.NormalizeReward(envs, gamma=gamma)
    envs = gym.wrappers.vector.TransformReward(envs, lambda reward: np.clip(reward, -10, 10))
    return envs


def wrapper(envs: Any, kind: type) -> Any:
    """The wrapper of type `kind` in the chain `envs`, `envs.env`, ..."""
    while not isinstance(envs, kind):
        envs = envs.env
    return envs


def layer_init(layer: nn.Linear, std: float = np.sqrt(2), bias_const: float = 0.0) -> nn.Linear:
    torch.nn.init.orthogonal_(layer.weight, std)
    torch.nn.init.constant_(layer.bias, bias_const)
    return layer


def mlp(sizes: list[int], out_std: float) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in itertools.pairwise(sizes[:-1]):
        layers += [layer_init(nn.Linear(a, b)), nn.Tanh()]
    layers.append(layer_init(nn.Linear(sizes[-2], sizes[-1]), std=out_std))
    return nn.Sequential(*layers)


class Agent(nn.Module):
    def __init__(self, obs_dim: int, act_dim: int, hidden: tuple[int, ...], log_std: float):
        super().__init__()
        self.critic = mlp([obs_dim, *hidden, 1], out_std=1.0)
        # A small last layer: the first policy is close to zero action, i.e. to the gait.
        self.actor_mean = mlp([obs_dim, *hidden, act_dim], out_std=0.01)
        self.actor_logstd = nn.Parameter(torch.full((1, act_dim), log_std))

    def get_value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x)

    def get_action_and_value(
        self, x: torch.Tensor, action: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        action_mean = self.actor_mean(x)
        action_logstd = self.actor_logstd.expand_as(action_mean)
        action_std = torch.exp(action_logstd)
        probs = Normal(action_mean, action_std)
        if action is None:
            action = probs.sample()
        return action, probs.log_prob(action).sum(1), probs.entropy().sum(1), self.critic(x)


def normalize_obs(obs: np.ndarray, stats: dict[str, Any]) -> np.ndarray:
    """What NormalizeObservation and the clip do to `obs`, with frozen statistics."""
    return np.clip((obs - stats["mean"]) / np.sqrt(stats["var"] + stats["epsilon"]), -10, 10)


class MeanAction:
    """The agent's deterministic action, its mean clipped to the bounds, on observations
    normalised with frozen statistics: SB3's ``predict``, for baselines.rollout."""

    def __init__(self, agent: Agent, stats: dict[str, Any]) -> None:
        self.agent, self.stats = agent, stats

    def predict(
        self, observation: np.ndarray, deterministic: bool = True
    ) -> tuple[np.ndarray, None]:
        with torch.no_grad():
            mean = self.agent.actor_mean(torch.Tensor(normalize_obs(observation, self.stats)))
        return np.clip(mean.numpy(), -1.0, 1.0), None


def held_out(args: Args, agent: Agent | None, stats: dict[str, Any]) -> dict[str, Any]:
    """Each held-out environment's first episode, `agent` deterministic (None: the gait).

    Environment i is seeded with eval_seed + i, as baselines.evaluate.policy's i-th
    episode, on the same judged episodes (baselines.rollout, baselines.config); returns
    are the task's raw reward, undiscounted.
    """
    task = next(task for task, env_id in hexapod_gym.ENV_IDS.items() if env_id == args.env_id)
    recipe = TrainArgs() if args.env_config is None else load(args.env_config)
    duration = {} if args.duration_s is None else {"duration_s": args.duration_s}
    envs = rollout.make_env(task, args.eval_episodes, args.eval_seed, recipe.judged_env(duration))
    policy = None if agent is None else MeanAction(agent, stats)
    episodes = rollout.first_episodes(envs, policy)
    envs.close()
    returns = [e.ret for e in episodes]
    yaws = [e.final_yaw_deg for e in episodes]
    return {
        "return_mean": float(np.mean(returns)),
        "return_std": float(np.std(returns)),
        "success_rate": float(np.mean([e.success for e in episodes])),
        "ended_early": sum(e.ended_early for e in episodes),
        "distance_m_mean": float(np.mean([e.distance_m for e in episodes])),
        "final_x_m": np.round([e.final_x_m for e in episodes], 2).tolist(),
        "final_y_m": np.round([e.final_y_m for e in episodes], 2).tolist(),
        "final_yaw_deg_mean": float(np.mean(yaws)),
        "final_yaw_deg_std": float(np.std(yaws)),
        "max_joint_speed_rad_s": max(e.max_joint_speed_rad_s for e in episodes),
        "few_feet_share": rollout.pooled_share(episodes, lambda e: e.few_feet_steps),
        "no_feet_share": rollout.pooled_share(episodes, lambda e: e.no_feet_steps),
        "returns": np.round(returns, 3).tolist(),
    }


if __name__ == "__main__":
    args = tyro.cli(Args)
    args.batch_size = int(args.num_envs * args.num_steps)
    args.minibatch_size = int(args.batch_size // args.num_minibatches)
    args.num_iterations = args.total_timesteps // args.batch_size
    task = args.env_id.split("/")[-1]
    run_name = args.name or f"{task}__{args.exp_name}__{args.seed}__{int(time.time())}"
    out = args.runs / run_name
    out.mkdir(parents=True, exist_ok=True)
    writer = SummaryWriter(str(out / "tb"))
    writer.add_text(
        "hyperparameters",
        "|param|value|\n|-|-|\n" + "\n".join(f"|{k}|{v}|" for k, v in vars(args).items()),
    )

    # TRY NOT TO MODIFY: seeding
    random.seed(args.seed)
    rng = np.random.default_rng(args.seed)
    torch.manual_seed(args.seed)
    torch.backends.cudnn.deterministic = args.torch_deterministic
    torch.set_num_threads(args.torch_threads)
    device = torch.device("cpu")

    # env setup
    envs = wrap(make_env(args, args.num_envs), args.gamma)
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert isinstance(envs.single_action_space, gym.spaces.Box), "continuous actions only"
    assert isinstance(envs.single_observation_space, gym.spaces.Box)
    obs_dim = int(np.prod(envs.single_observation_space.shape))
    act_dim = int(np.prod(envs.single_action_space.shape))

    agent = Agent(obs_dim, act_dim, args.hidden, args.log_std_init).to(device)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)

    # ALGO Logic: Storage setup
    obs = torch.zeros((args.num_steps, args.num_envs, obs_dim)).to(device)
    actions = torch.zeros((args.num_steps, args.num_envs, act_dim)).to(device)
    logprobs = torch.zeros((args.num_steps, args.num_envs)).to(device)
    rewards = torch.zeros((args.num_steps, args.num_envs)).to(device)
    terminations = torch.zeros((args.num_steps, args.num_envs)).to(device)
    # restarts[t, i]: environment i's step t is NEXT_STEP's restart step (its previous
    # step ended an episode): no transition of the task, left out of the loss.
    restarts = torch.zeros((args.num_steps, args.num_envs), dtype=torch.bool).to(device)
    values = torch.zeros((args.num_steps, args.num_envs)).to(device)

    # TRY NOT TO MODIFY: start the game
    global_step = 0
    episodes = 0
    recent_returns: list[float] = []
    load_start = os.getloadavg()
    start_time = time.time()
    next_obs_np, _reset_infos = envs.reset(seed=args.seed)
    next_obs = torch.Tensor(next_obs_np).to(device)
    next_restart = torch.zeros(args.num_envs, dtype=torch.bool).to(device)

    for iteration in range(1, args.num_iterations + 1):
        # Annealing the rate if instructed to do so.
        if args.anneal_lr:
            frac = 1.0 - (iteration - 1.0) / args.num_iterations
            optimizer.param_groups[0]["lr"] = frac * args.learning_rate
        term_sums: dict[str, float] = {}
        live_steps = 0

        for step in range(0, args.num_steps):
            global_step += args.num_envs
            obs[step] = next_obs
            restarts[step] = next_restart

            # ALGO LOGIC: action logic
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(next_obs)
                values[step] = value.flatten()
            actions[step] = action
            logprobs[step] = logprob

            # TRY NOT TO MODIFY: execute the game and log data.
            next_obs_np, reward, terminated, truncated, infos = envs.step(action.cpu().numpy())
            # Where an episode ended, next_obs_np is its last observation (NEXT_STEP);
            # the environment's next step is the restart.
            next_restart = torch.as_tensor(np.logical_or(terminated, truncated)).to(device)
            rewards[step] = torch.as_tensor(reward, dtype=torch.float32).to(device).view(-1)
            terminations[step] = torch.as_tensor(terminated, dtype=torch.float32).to(device)
            next_obs = torch.Tensor(next_obs_np).to(device)

            # Restart steps carry the reset's info only, so the masks leave them out.
            for key in infos:
                if key.startswith("reward_"):
                    present = infos[f"_{key}"]
                    term_sums[key] = term_sums.get(key, 0.0) + float(infos[key][present].sum())
            live_steps += int((~restarts[step]).sum())
            if "episode" in infos:
                for i in np.flatnonzero(infos["_episode"]):
                    episodes += 1
                    recent_returns = [*recent_returns[-99:], float(infos["episode"]["r"][i])]
                    for chart, number in (
                        ("episodic_return", infos["episode"]["r"][i]),
                        ("episodic_length", infos["episode"]["l"][i]),
                        ("episodic_distance", infos["distance"][i]),
                        ("episodic_success", infos["is_success"][i]),
                    ):
                        writer.add_scalar(f"charts/{chart}", number, global_step)

        # bootstrap value if not done
        with torch.no_grad():
            next_value = agent.get_value(next_obs).reshape(1, -1)
            advantages = torch.zeros_like(rewards).to(device)
            lastgaelam = torch.zeros(args.num_envs).to(device)
            for t in reversed(range(args.num_steps)):
                nextvalues = next_value if t == args.num_steps - 1 else values[t + 1]
                # After the last step of an episode, the next stored observation is that
                # episode's last one (NEXT_STEP), and nextvalues is its value. A
                # termination has no future; a truncation (the time limit, which the
                # observation does not show) keeps it: bootstrap from V(last obs).
                delta = rewards[t] + args.gamma * nextvalues * (1.0 - terminations[t]) - values[t]
                # A restart step has no advantage, and its zero stops the sum at the
                # episode's end, whether it terminated or was truncated.
                lastgaelam = ~restarts[t] * (delta + args.gamma * args.gae_lambda * lastgaelam)
                advantages[t] = lastgaelam
            returns = advantages + values

        # flatten the batch, without the restart steps (their action was ignored)
        keep = ~restarts.reshape(-1)
        b_obs = obs.reshape((-1, obs_dim))[keep]
        b_logprobs = logprobs.reshape(-1)[keep]
        b_actions = actions.reshape((-1, act_dim))[keep]
        b_advantages = advantages.reshape(-1)[keep]
        b_returns = returns.reshape(-1)[keep]
        b_values = values.reshape(-1)[keep]

        # Optimizing the policy and value network
        b_inds = np.arange(len(b_obs))
        clipfracs = []
        for _epoch in range(args.update_epochs):
            rng.shuffle(b_inds)
            for mb_inds in np.array_split(b_inds, args.num_minibatches):
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(
                    b_obs[mb_inds], b_actions[mb_inds]
                )
                logratio = newlogprob - b_logprobs[mb_inds]
                ratio = logratio.exp()

                with torch.no_grad():
                    # calculate approx_kl http://joschu.net/blog/kl-approx.html
                    old_approx_kl = (-logratio).mean()
                    approx_kl = ((ratio - 1) - logratio).mean()
                    clipfracs += [((ratio - 1.0).abs() > args.clip_coef).float().mean().item()]

                mb_advantages = b_advantages[mb_inds]
                if args.norm_adv:
                    mb_advantages = (mb_advantages - mb_advantages.mean()) / (
                        mb_advantages.std() + 1e-8
                    )

                # Policy loss
                pg_loss1 = -mb_advantages * ratio
                pg_loss2 = -mb_advantages * torch.clamp(
                    ratio, 1 - args.clip_coef, 1 + args.clip_coef
                )
                pg_loss = torch.max(pg_loss1, pg_loss2).mean()

                # Value loss
                newvalue = newvalue.view(-1)
                if args.clip_vloss:
                    v_loss_unclipped = (newvalue - b_returns[mb_inds]) ** 2
                    v_clipped = b_values[mb_inds] + torch.clamp(
                        newvalue - b_values[mb_inds], -args.clip_coef, args.clip_coef
                    )
                    v_loss_clipped = (v_clipped - b_returns[mb_inds]) ** 2
                    v_loss_max = torch.max(v_loss_unclipped, v_loss_clipped)
                    v_loss = 0.5 * v_loss_max.mean()
                else:
                    v_loss = 0.5 * ((newvalue - b_returns[mb_inds]) ** 2).mean()

                entropy_loss = entropy.mean()
                loss = pg_loss - args.ent_coef * entropy_loss + v_loss * args.vf_coef

                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()

            if args.target_kl is not None and approx_kl > args.target_kl:
                break

        y_pred, y_true = b_values.cpu().numpy(), b_returns.cpu().numpy()
        var_y = np.var(y_true)
        explained_var = np.nan if var_y == 0 else 1 - np.var(y_true - y_pred) / var_y

        # TRY NOT TO MODIFY: record rewards for plotting purposes
        writer.add_scalar("charts/learning_rate", optimizer.param_groups[0]["lr"], global_step)
        writer.add_scalar("losses/value_loss", v_loss.item(), global_step)
        writer.add_scalar("losses/policy_loss", pg_loss.item(), global_step)
        writer.add_scalar("losses/entropy", entropy_loss.item(), global_step)
        writer.add_scalar("losses/old_approx_kl", old_approx_kl.item(), global_step)
        writer.add_scalar("losses/approx_kl", approx_kl.item(), global_step)
        writer.add_scalar("losses/clipfrac", np.mean(clipfracs), global_step)
        writer.add_scalar("losses/explained_variance", explained_var, global_step)
        writer.add_scalar("charts/action_std", agent.actor_logstd.exp().mean().item(), global_step)
        for key, total in term_sums.items():
            writer.add_scalar(f"rewards/{key}", total / max(live_steps, 1), global_step)
        sps = int(global_step / (time.time() - start_time))
        writer.add_scalar("charts/SPS", sps, global_step)
        mean_return = np.mean(recent_returns[-20:]) if recent_returns else float("nan")
        print(
            f"global_step={global_step}, episodes={episodes}, "
            f"return (last 20)={mean_return:.2f}, SPS={sps}",
            flush=True,
        )

    wall_s = time.time() - start_time
    load_end = os.getloadavg()
    obs_norm = wrapper(envs, gym.wrappers.vector.NormalizeObservation)
    reward_norm = wrapper(envs, gym.wrappers.vector.NormalizeReward)
    stats = {
        "mean": obs_norm.obs_rms.mean.copy(),
        "var": obs_norm.obs_rms.var.copy(),
        "count": float(obs_norm.obs_rms.count),
        "epsilon": obs_norm.epsilon,
        "return_var": float(reward_norm.return_rms.var),
    }
    torch.save(
        {"agent": agent.state_dict(), "obs_rms": stats, "args": dataclasses.asdict(args)},
        out / "model.pt",
    )
    envs.close()

    # Held-out evaluation: the deterministic policy and the gait on the same seeds.
    eval_start = time.time()
    agent.eval()
    policy = held_out(args, agent, stats)
    gait = held_out(args, None, stats)
    for key in ("return_mean", "success_rate", "distance_m_mean", "max_joint_speed_rad_s"):
        writer.add_scalar(f"eval/{key}", policy[key], global_step)
        writer.add_scalar(f"eval/gait_{key}", gait[key], global_step)
    writer.close()
    final_mean = float(np.mean(recent_returns[-20:])) if recent_returns else math.nan
    summary = {
        "command": command_line(),
        "args": json.loads(json.dumps(dataclasses.asdict(args), default=str)),
        "env_overrides": env_overrides(args),
        "global_step": global_step,
        "wall_s": wall_s,
        "eval_s": time.time() - eval_start,
        "sps": global_step / wall_s,
        "episodes": episodes,
        "final_mean_return": final_mean,
        "load_average": {"start": load_start, "end": load_end},
        "eval": {"seed": args.eval_seed, "episodes": args.eval_episodes},
        "policy": policy,
        "gait": gait,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(
        f"done: {global_step:,} steps in {wall_s / 60:.1f} min, {episodes} episodes, "
        f"training return (last 20) {final_mean:.2f}; held-out ({args.eval_episodes} from seed "
        f"{args.eval_seed}): policy {policy['return_mean']:.2f} +/- {policy['return_std']:.2f}, "
        f"success {policy['success_rate']:.0%}; gait {gait['return_mean']:.2f}, "
        f"success {gait['success_rate']:.0%}: {out}"
    )
