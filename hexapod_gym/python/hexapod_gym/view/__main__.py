r"""``python -m hexapod_gym.view``: play an episode in the browser, with its plots.

Examples::

    python -m hexapod_gym.view stairs                      # the paper's gait (zero action)
    python -m hexapod_gym.view stairs --policy runs/train/best_model.zip \\
        --vecnormalize runs/train/best_vecnormalize.pkl --seed 10000
    python -m hexapod_gym.view --policy stairs_hard        # a policy that ships, on its task
    python -m hexapod_gym.view stairs --record stairs.npz  # keep it (frames stored too)
    python -m hexapod_gym.view --episode stairs.npz        # play a kept one

A task (or a task file) runs one episode first (the zero action, or ``--policy``),
then serves the viewer on 127.0.0.1 and prints its address; Ctrl-C stops it.
``--policy`` takes a Stable-Baselines3 ``.zip`` (``--algo``, default PPO; with
``--vecnormalize``, its observation statistics) or ``module:function``, a function
returning a policy (observation -> action), or the name of a policy that ships
(:mod:`hexapod_gym.policies`), which runs on the environment it was trained for
(``policy.make_env()``: its task and keyword arguments, ``--set`` on top), so the
task may be left out. ``--record`` writes the episode
(:mod:`hexapod_gym.view.episode`): its series, its keyframes and, unless
``--no-frames``, each step's picture as a JPEG, so that ``--episode`` plays it
without the simulator; with this package's version it replays instead, at any camera.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hexapod_gym.view import episode as episodes
from hexapod_gym.view._server import LoopbackServer

__all__ = ["load_policy", "main", "serve"]


def serve(
    episode: episodes.Episode,
    *,
    port: int | None = None,
    width: int = 640,
    height: int = 480,
    stored_frames: bool = False,
) -> LoopbackServer:
    """Serves the viewer of ``episode`` on 127.0.0.1 (a background thread); returns the server.

    ``stored_frames`` shows the episode's JPEGs even where it could replay.
    ``server.stop()`` stops it.
    """
    from hexapod_gym.view._picture import Camera
    from hexapod_gym.view.page import frame_source, make_document

    frame_source(episode, Camera({}, width, height), stored_frames)  # fails here, not per tab

    def document(doc: Any) -> None:
        make_document(doc, episode, width=width, height=height, stored_frames=stored_frames)

    return LoopbackServer(document, port)


def load_policy(spec: str, *, vecnormalize: str | None = None, algo: str = "PPO") -> Any:
    """A policy (observation -> action) from ``spec``: an SB3 ``.zip`` or ``module:function``.

    A name that is neither a file nor ``module:function`` is looked up in
    ``hexapod_gym.policies`` (the policies that ship), where that module exists.

    Raises:
        FileNotFoundError: no such file or shipped policy.
    """
    if ":" in spec and not Path(spec).exists():
        module, _, name = spec.partition(":")
        return getattr(importlib.import_module(module), name)()
    path = Path(spec)
    if not path.exists():
        if _is_shipped(spec):
            from hexapod_gym import policies

            return policies.load(spec)
        raise FileNotFoundError(f"--policy {spec}: no such file")
    import stable_baselines3

    model = getattr(stable_baselines3, algo).load(str(path), device="cpu")
    norm = None
    if vecnormalize is not None:
        import pickle

        with open(vecnormalize, "rb") as f:
            norm = pickle.load(f)  # VecNormalize without its venv: statistics only

    def policy(obs: np.ndarray) -> np.ndarray:
        seen = obs if norm is None else norm.normalize_obs(obs)
        action, _ = model.predict(seen, deterministic=True)
        return np.asarray(action, dtype=np.float32)

    return policy


def _is_shipped(spec: str) -> bool:
    """Whether ``spec`` names a policy that ships (and is not a file or a factory)."""
    from hexapod_gym import policies

    return ":" not in spec and not Path(spec).exists() and spec in policies.available()


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def main(argv: Sequence[str] | None = None) -> int:
    """The command line (see the module docs); returns the exit status."""
    parser = argparse.ArgumentParser(
        prog="python -m hexapod_gym.view",
        description="Play an episode in the browser (127.0.0.1), with its plots.",
    )
    parser.add_argument("task", nargs="?", help="a task name or task file (not with --episode)")
    parser.add_argument("--episode", type=Path, help="a recorded episode (.npz) to play")
    parser.add_argument("--policy", help="an SB3 .zip, or module:function returning a policy")
    parser.add_argument("--vecnormalize", help="the policy's VecNormalize statistics (.pkl)")
    parser.add_argument("--algo", default="PPO", help="the SB3 algorithm of --policy's .zip")
    parser.add_argument("--seed", type=int, default=0, help="the episode's reset seed")
    parser.add_argument("--max-steps", type=int, help="stop the episode after this many steps")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a config override, e.g. task.terrain.step_rise_m=0.028 (JSON values)",
    )
    parser.add_argument("--record", type=Path, help="write the episode to this .npz")
    parser.add_argument(
        "--no-frames", action="store_true", help="record without the JPEG frames (replay only)"
    )
    parser.add_argument(
        "--stored-frames",
        action="store_true",
        help="show the episode's stored frames even where it could replay",
    )
    parser.add_argument("--port", type=int, help="the port on 127.0.0.1 (default: a free one)")
    parser.add_argument("--width", type=int, default=640, help="picture width in pixels")
    parser.add_argument("--height", type=int, default=480, help="picture height in pixels")
    parser.add_argument(
        "--no-serve", action="store_true", help="record only (with --record), serve nothing"
    )
    args = parser.parse_args(argv)
    shipped = args.policy is not None and _is_shipped(args.policy)
    if args.episode is not None and (args.task is not None or args.policy is not None):
        parser.error("--episode FILE plays a recorded episode: no task or --policy with it")
    if args.episode is None and args.task is None and not shipped:
        parser.error("give a task, --episode FILE, or --policy NAME of a policy that ships")
    camera = {"width_px": args.width, "height_px": args.height}

    if args.episode is not None:
        episode = episodes.load(args.episode)
    else:
        from hexapod_gym import HexapodEnv

        overrides = {}
        for item in args.set:
            key, sep, value = item.partition("=")
            if not sep:
                parser.error(f"--set {item}: expected KEY=VALUE")
            overrides[key] = _value(value)
        policy: Any = None
        description = "zero action (the paper's gait)"
        if args.policy:
            policy = load_policy(args.policy, vecnormalize=args.vecnormalize, algo=args.algo)
            description = f"policy {args.policy}"
        if shipped:
            # Its observation has the layout it was trained on (the task's options in its
            # env_kwargs), which the plain task may not have.
            if args.task is not None and args.task != policy.task:
                parser.error(
                    f"--policy {args.policy} was trained on {policy.task}, not {args.task}"
                )
            env = policy.make_env(**overrides)
        else:
            env = HexapodEnv(args.task, **overrides)
        started = time.perf_counter()

        def progress(done: int, total: int) -> None:
            print(f"  step {done} / {total}", end="\r", file=sys.stderr, flush=True)

        episode = episodes.record(
            env,
            policy,
            seed=args.seed,
            max_steps=args.max_steps,
            frames=args.record is not None and not args.no_frames,
            camera=camera,
            description=description,
            progress=progress,
        )
        env.close()
        meta = episode.meta
        print(
            f"{meta['task']}, seed {args.seed}: {episode.steps} steps in "
            f"{time.perf_counter() - started:.1f} s, return {meta['return']:+.3f}, "
            f"{'success' if meta['is_success'] else 'no success'}",
            file=sys.stderr,
        )
        if args.record is not None:
            print(f"recorded: {episode.save(args.record)}", file=sys.stderr)
    if args.no_serve:
        return 0
    server = serve(
        episode,
        port=args.port,
        width=args.width,
        height=args.height,
        stored_frames=args.stored_frames,
    )
    print(f"hexapod_gym viewer: {server.url}  (Ctrl-C stops it)", flush=True)
    try:
        while server.is_running:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
