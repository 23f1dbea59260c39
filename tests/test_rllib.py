"""Ray RLlib: PPO on a two-node Ray cluster on this machine, every socket on 127.0.0.1.

One test, about a minute and a half on 2 cores (most of it Ray's start and torch's
import in each worker): a cluster of two nodes of one CPU each, ``ppo_config`` with
two env runners, one training iteration. It asserts where the runners ran, that they
sampled finite returns from non-overlapping seeds, and that no Ray process of the test
listened or connected on any address but loopback.
"""

from __future__ import annotations

import ipaddress
import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

# Before Ray is imported: no usage statistics, and every address Ray resolves by itself is
# loopback (Ray's own switch for single-machine clusters; the nodes are given 127.0.0.1 too).
os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"

import ray
from ray.cluster_utils import Cluster

from hexapod_gym import HexapodVectorEnv
from hexapod_gym.rllib import RunnerSeeds, make_runner_env, ppo_config

LOOPBACK = "127.0.0.1"
ROOT = Path(__file__).resolve().parent.parent
NODE = {"num_cpus": 1, "node_ip_address": LOOPBACK, "object_store_memory": 100 * 2**20}

pytestmark = [
    pytest.mark.filterwarnings(
        # Ray and RLlib warn about their own deprecations and about the test's small cluster.
        "ignore::DeprecationWarning",
        "ignore::UserWarning",
        "ignore::FutureWarning",
        "ignore::ResourceWarning",
    ),
    pytest.mark.heavy,  # a cluster's start: `make test-fast` leaves it out
]


@pytest.fixture
def cluster() -> Iterator[Cluster]:
    head = {**NODE, "include_dashboard": False}
    cluster = Cluster(initialize_head=True, head_node_args=head)
    cluster.add_node(**NODE)
    ray.init(address=cluster.address, _node_ip_address=LOOPBACK, include_dashboard=False)
    yield cluster
    ray.shutdown()
    cluster.shutdown()


def test_ppo_trains_on_two_nodes_with_every_socket_on_loopback(cluster: Cluster) -> None:
    nodes = [node for node in ray.nodes() if node["Alive"]]
    assert len(nodes) == 2
    assert {node["NodeManagerAddress"] for node in nodes} == {LOOPBACK}
    assert cluster.address.split(":")[0] == LOOPBACK, "the control service (GCS)"
    config = ppo_config(
        "straight", num_env_runners=2, num_envs_per_env_runner=4, seed=5, duration_s=2.0
    ).training(train_batch_size_per_learner=400, minibatch_size=100, num_epochs=1)
    algo = config.build_algo()
    try:
        result = algo.train()
        where = algo.env_runner_group.foreach_env_runner(
            lambda runner: (runner.worker_index, ray.get_runtime_context().get_node_id()),
            local_env_runner=False,
        )
        seeds = algo.env_runner_group.foreach_env_runner(
            lambda runner: seeds_of(runner.env), local_env_runner=False
        )
        sockets = ray_sockets()
    finally:
        algo.stop()
    assert sorted(index for index, _ in where) == [1, 2]
    assert {node for _, node in where} == {node["NodeID"] for node in nodes}, "one per node"
    sampled = result["env_runners"]
    assert sampled["num_env_steps_sampled"] >= 400
    assert np.isfinite(sampled["episode_return_mean"])
    # RLlib reset runner r with 5 + r; its 4 environments took 5 + 4 r + i: no overlap.
    assert sorted(seeds) == [[9, 10, 11, 12], [13, 14, 15, 16]]
    assert len(sockets) > 10, f"found too few sockets of Ray's processes: {sockets}"
    off_loopback = [s for s in sockets if any(a != LOOPBACK for a in addresses(s))]
    assert not off_loopback, off_loopback


def test_ppo_config_refuses_same_step_and_bad_keys_before_any_worker() -> None:
    with pytest.raises(ValueError, match=r"RLlib's env runners need AutoresetMode\.NEXT_STEP"):
        ppo_config("straight", autoreset_mode=AutoresetMode.SAME_STEP)
    with pytest.raises(TypeError, match='"step_rise" is not a config key'):
        ppo_config("stairs", step_rise=0.02)
    with pytest.raises(ValueError, match="num_envs_per_env_runner >= 1"):
        ppo_config("straight", num_envs_per_env_runner=0)


def test_runner_seeds_are_spaced_by_the_number_of_environments() -> None:
    env = make_runner_env(
        {"task": "straight", "num_threads": 1, "runner_base_seed": 100, "num_envs": 3}
    )
    assert isinstance(env, RunnerSeeds) and isinstance(env.unwrapped, HexapodVectorEnv)
    assert env.unwrapped.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    spaced, _ = env.reset(seed=102)  # runner 2
    direct, _ = HexapodVectorEnv(3, seed=0).reset(seed=106)
    np.testing.assert_array_equal(spaced, direct)
    single = make_runner_env({"task": "straight", "num_threads": 1, "runner_base_seed": 100})
    assert single.observation_space == env.single_observation_space


def test_train_rllib_trains_checkpoints_and_evaluates_against_the_gait(tmp_path: Path) -> None:
    command = [
        sys.executable,
        "-m",
        "baselines.train.rllib",
        *("--iterations", "2", "--train-batch", "400", "--minibatch", "100", "--epochs", "1"),
        *("--num-env-runners", "1", "--num-envs-per-env-runner", "4", "--checkpoint-every", "1"),
        *("--episodes", "2", "--duration-s", "1.0", "--runs", str(tmp_path), "--name", "r"),
    ]
    subprocess.run(command, check=True, capture_output=True, timeout=240, cwd=ROOT)
    run = tmp_path / "r"
    train = json.loads((run / "train.json").read_text())
    assert train["env_steps"] >= 800 and train["wall_s"] > 0
    assert {node["address"] for node in train["nodes"]} == {LOOPBACK}
    assert (run / "checkpoints" / "iter_1").is_dir() and (run / "checkpoints" / "final").is_dir()
    assert any((run / "tb").iterdir()), "TensorBoard scalars"
    policies = json.loads((run / "evaluate.json").read_text())["policies"]
    assert set(policies) == {"analytic gait", "residual PPO (RLlib)"}
    for summary in policies.values():
        assert len(summary["episodes"]) == 2 and np.isfinite(summary["return_mean"])
    # The policy's mean action is a small residual at first: it walks about as the gait.
    gait, ppo = (policies[k]["distance_m_mean"] for k in ("analytic gait", "residual PPO (RLlib)"))
    assert abs(ppo - gait) < 0.5 * gait, (ppo, gait)


def seeds_of(env: Any) -> list[int] | None:
    """The seeds a runner's environments took (RunnerSeeds under RLlib's own wrappers)."""
    while not isinstance(env, RunnerSeeds):
        env = env.env
    return env.env_seeds


# The runners call the functions above: Ray sends them by value, not as this module's names
# (which a worker could not import).
ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])


# ---- the sockets of Ray's processes, from /proc (no psutil) ----


def ray_sockets() -> list[str]:
    """Every TCP socket of this process's descendants, as ``local -> remote`` (IPv4 and v6)."""
    inodes = {inode for pid in descendants(os.getpid()) for inode in socket_inodes(pid)}
    rows = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if int(fields[9]) in inodes:
                rows.append(f"{decode(fields[1])} -> {decode(fields[2])}")
    return rows


def addresses(row: str) -> list[str]:
    """The addresses of a ``local -> remote`` row; a listening socket has no remote."""
    local, remote = (part.strip() for part in row.split("->"))
    return [local] if remote in ("0.0.0.0", "::") else [local, remote]


def decode(hex_address: str) -> str:
    """``0100007F:1F90`` -> ``127.0.0.1`` (the port dropped); IPv4-mapped IPv6 as IPv4."""
    address = bytes.fromhex(hex_address.split(":")[0])
    # The kernel prints each 32-bit word in host (little-endian) order.
    words = b"".join(address[i : i + 4][::-1] for i in range(0, len(address), 4))
    if len(words) == 4:
        return str(ipaddress.IPv4Address(words))
    ipv6 = ipaddress.IPv6Address(words)
    return str(ipv6.ipv4_mapped or ipv6)


def descendants(root: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, stack = set(), [root]
    while stack:
        pid = stack.pop()
        found.add(pid)
        stack.extend(children.get(pid, []))
    return found


def socket_inodes(pid: int) -> set[int]:
    inodes = set()
    try:
        links = list(Path(f"/proc/{pid}/fd").iterdir())
    except OSError:
        return inodes
    for link in links:
        try:
            target = os.readlink(link)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(int(target[8:-1]))
    return inodes
