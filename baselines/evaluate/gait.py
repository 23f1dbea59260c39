"""The paper's walking plan with the analytic gait: Table 2 and Figures 5, 7-10 redrawn.

Runs the analytic gait (zero residual) on the ``course`` task (the whole plan
of Table 2) and on each single-phase task, then writes ``runs/<name>/report.md``
beside PNG figures:

- ``fig5_joint_angles_leg5.png``: alpha, beta, gamma of leg 5 (paper Figure 5);
- ``fig7_displacement.png``: body-centre x, y, z (Figure 7);
- ``fig8_velocity.png``: body-centre velocity, world frame (Figure 8);
- ``fig9_attitude.png``: roll, pitch, yaw (Figure 9);
- ``fig10_normal_force_leg5.png``: normal force on leg 5's foot (Figure 10).

With ``--video``, also ``course.mp4``: the course episode at one frame per
control step (``render_fps``, 25 fps: real time), 640 x 480, drawn by the
headless renderer and written with imageio's ffmpeg plugin (the ``video``
extra: ``pip install 'hexapod_gym[video]'``; imageio-ffmpeg ships its own ffmpeg).

Usage::

    python -m baselines.evaluate.gait                  # runs/eval_gait/
    python -m baselines.evaluate.gait --name mine --seed 3
    python -m baselines.evaluate.gait --video          # runs/eval_gait/course.mp4 too

The paper's frame calls the road's direction "Y"; ours is x (z up, y to the
left: the world frame of HexapodEnv's docs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: no display needed
import matplotlib.pyplot as plt
import numpy as np
import tyro

from baselines.rollout import Step, first_episodes, make_env

#: Table 2 of the paper: (phase, detail, target, unit, duration in s).
TABLE_2 = [
    ("1", "Straight", 1200.0, "mm", 24.0),
    ("2", "Turn", 90.0, "degree", 12.0),
    ("3", "Climb", 1600.0, "mm", 44.0),
]
LEG5 = 4  # legs are 1-6; index 4 is leg 5, the paper's example leg


@dataclass
class Trace:
    """Per-step record of one episode of the analytic gait."""

    task: str
    dt: float
    time: list[float] = field(default_factory=list)
    position: list[np.ndarray] = field(default_factory=list)
    attitude: list[np.ndarray] = field(default_factory=list)
    leg5_angles: list[np.ndarray] = field(default_factory=list)
    leg5_force: list[float] = field(default_factory=list)
    success: float = 0.0
    fell: bool = False

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            "t": np.asarray(self.time),
            "xyz": np.asarray(self.position),
            "rpy": np.asarray(self.attitude),
            "q5": np.asarray(self.leg5_angles),
            "f5": np.asarray(self.leg5_force),
        }

    def at(self, seconds: float) -> int:
        """Index of the step that ends at `seconds`."""
        return min(max(round(seconds / self.dt) - 1, 0), len(self.time) - 1)


def run_analytic_gait(
    task: str, seed: int, duration_s: float | None = None, video: Path | None = None
) -> Trace:
    """One whole episode of `task` with zero actions (optionally cut to `duration_s`).

    With `video`, also writes the episode there as an MP4: the start, then one
    frame after each step but the last.
    """
    # The paper's experiment: no reset noise (the v1 tasks' default is 0.03 rad).
    overrides: dict[str, float] = {"reset_noise_scale": 0.0}
    if duration_s is not None:
        overrides["duration_s"] = duration_s
    env = make_env(task, 1, seed, overrides, num_threads=1, render=video is not None)
    angles = env.obs_slices["joint_angles"]
    trace = Trace(task=task, dt=env.dt)

    def record(step: Step) -> None:
        if not step.live[0]:
            return
        info = step.infos[0]
        trace.time.append(len(trace.time) * trace.dt + trace.dt)
        trace.position.append(
            np.array([info["x_position"], info["y_position"], info["z_position"]])
        )
        trace.attitude.append(np.array([info["roll"], info["pitch"], info["yaw"]]))
        trace.leg5_angles.append(step.last_obs[0, angles][3 * LEG5 : 3 * LEG5 + 3].copy())
        trace.leg5_force.append(float(info["foot_forces"][LEG5]))

    (episode,) = first_episodes(env, video=video, on_step=record)
    env.close()
    trace.success = float(episode.success)
    trace.fell = episode.ended_early
    return trace


def course_phases(course: Trace) -> list[float]:
    """What the course achieved per Table 2 row: mm straight, degrees turned, mm climbed."""
    a = course.arrays()
    start, straight_end = a["xyz"][0], a["xyz"][course.at(24.0)]
    turn_end, end = course.at(36.0), course.at(80.0)
    turned = math.degrees(a["rpy"][turn_end, 2] - a["rpy"][course.at(24.0), 2])
    climbed = np.linalg.norm(a["xyz"][end, :2] - a["xyz"][turn_end, :2])
    return [1e3 * (straight_end[0] - start[0]), turned, 1e3 * climbed]


def table_2(course: Trace) -> str:
    rows = [
        "| Phase | Detail | Paper | Ours (simulation) | Error | Duration |",
        "|---|---|---|---|---|---|",
    ]
    for (phase, detail, target, unit, duration), ours in zip(
        TABLE_2, course_phases(course), strict=True
    ):
        error = 100.0 * (ours - target) / target
        rows.append(
            f"| {phase} | {detail} | {target:.0f} {unit} | {ours:.1f} {unit} | {error:+.1f} % "
            f"| {duration:.0f} s |"
        )
    return "\n".join(rows)


def single_tasks(traces: list[Trace]) -> str:
    rows = [
        "| Task | Duration | Forward / mm | Sideways / mm | Yaw / deg | Height / mm "
        "| Success | Fell |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for t in traces:
        a = t.arrays()
        d = a["xyz"][-1] - a["xyz"][0]
        yaw = math.degrees(a["rpy"][-1, 2] - a["rpy"][0, 2])
        rows.append(
            f"| `{t.task}` | {a['t'][-1]:.0f} s | {1e3 * d[0]:.1f} | {1e3 * d[1]:.1f} | "
            f"{yaw:.1f} | {1e3 * d[2]:.1f} | {t.success:.0f} | {t.fell} |"
        )
    return "\n".join(rows)


def plot(path: Path, t: np.ndarray, series: dict[str, np.ndarray], ylabel: str, title: str) -> None:
    fig, ax = plt.subplots(figsize=(8, 3.6), dpi=110)
    for label, values in series.items():
        ax.plot(t, values, label=label, linewidth=1.2)
    for boundary in (24.0, 36.0):
        ax.axvline(boundary, color="0.75", linewidth=0.8, linestyle="--")
    ax.set_xlabel("time / s")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def figures(course: Trace, out: Path) -> list[str]:
    a = course.arrays()
    t = a["t"]
    velocity = np.gradient(a["xyz"], course.dt, axis=0)
    names = []

    def save(name: str, series: dict[str, np.ndarray], ylabel: str, title: str) -> None:
        plot(out / name, t, series, ylabel, title)
        names.append(name)

    deg = np.degrees
    save(
        "fig5_joint_angles_leg5.png",
        {f"{j} (leg 5)": deg(a["q5"][:, k]) for k, j in enumerate(["alpha", "beta", "gamma"])},
        "joint angle / deg",
        "Joint angles of leg 5 (paper Figure 5)",
    )
    save(
        "fig7_displacement.png",
        {f"{axis}": 1e3 * a["xyz"][:, k] for k, axis in enumerate("xyz")},
        "body centre / mm",
        "Displacement of the body centre (paper Figure 7)",
    )
    save(
        "fig8_velocity.png",
        {f"v{axis}": 1e3 * velocity[:, k] for k, axis in enumerate("xyz")},
        "velocity / (mm/s)",
        "Velocity of the body centre (paper Figure 8)",
    )
    save(
        "fig9_attitude.png",
        {name: deg(a["rpy"][:, k]) for k, name in enumerate(["roll", "pitch", "yaw"])},
        "angle / deg",
        "Attitude of the body (paper Figure 9)",
    )
    save(
        "fig10_normal_force_leg5.png",
        {"leg 5": a["f5"]},
        "normal force / N",
        "Normal force on the foot of leg 5 (paper Figure 10)",
    )
    return names


def write_report(
    course: Trace, singles: list[Trace], names: list[str], out: Path, video: str | None = None
) -> Path:
    a = course.arrays()
    settled = a["rpy"][a["t"] > 1.0] if a["t"][-1] > 1.0 else a["rpy"]
    roll, pitch = (np.degrees(np.abs(settled[:, k])).max() for k in (0, 1))
    lines = [
        "# The analytic gait against the paper's walking plan",
        "",
        "The paper's gait (zero residual) on the `course` task: Table 2, phase by phase. "
        "Straight: x travelled in the first 24 s; turn: yaw gained from 24 s to 36 s; "
        "climb: distance walked from 36 s to 80 s.",
        "",
        table_2(course),
        "",
        f"Height gained on the stairs: {1e3 * (a['xyz'][-1, 2] - a['xyz'][0, 2]):.1f} mm; "
        f"largest |roll| {roll:.2f} deg and |pitch| {pitch:.2f} deg after the first second; "
        f"success {course.success:.0f}, fell: {course.fell}.",
        "",
        "## Each phase on its own task",
        "",
        single_tasks(singles),
        "",
        "## Figures (course)",
        "",
        *[f"![{name}]({name})" for name in names],
        "",
        *([f"Video of the course episode: [{video}]({video}).", ""] if video else []),
    ]
    report = out / "report.md"
    report.write_text("\n".join(lines))
    return report


@dataclass
class Args:
    """The paper's walking plan with the analytic gait: Table 2 and Figures 5, 7-10 redrawn."""

    name: str = "eval_gait"
    """the report's folder under --runs."""
    seed: int = 0
    """the episodes' seed."""
    runs: Path = Path("runs")
    """where run folders go."""
    duration_s: float | None = None
    """cut every episode to this many seconds (smoke tests; the table then means nothing)."""
    video: bool = False
    """also write course.mp4, the course episode (needs the video extra)."""


def main(args: Args) -> None:
    out = args.runs / args.name
    out.mkdir(parents=True, exist_ok=True)
    video = out / "course.mp4" if args.video else None
    course = run_analytic_gait("course", args.seed, args.duration_s, video)
    singles = [
        run_analytic_gait(task, args.seed, args.duration_s)
        for task in ("straight", "turn", "stairs")
    ]
    report = write_report(course, singles, figures(course, out), out, video.name if video else None)
    print(table_2(course))
    if video is not None:
        print(f"video: {video}")
    print(f"report: {report}")


if __name__ == "__main__":
    main(tyro.cli(Args))
