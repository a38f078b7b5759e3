"""``upu3 animate``: the mechanism moving along a motion, as a GIF (Pillow) or an MP4
(ffmpeg) for slides, drawn with matplotlib from the bodies' points of the solve."""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ...dynamics import solve_motion
from ...io.output import open_output
from ...kinematics.bodies import MechanismPoints, mechanism_points
from ...model.paper import LEG_NAMES
from ..arguments import UsageError
from ..inputs import RunInputs, add_condition_limit, add_model_options, add_motion_options

ANIMATE_SAMPLES = 61  # frames when neither --times nor --samples is given
MAX_FRAMES = 2001
LEG_COLOURS = ("#1f4e9c", "#d1495b", "#2a9d55")
FORMATS = (".gif", ".mp4")


def register(commands) -> None:
    """Add ``upu3 animate`` to the subcommands ``commands``."""
    animate = commands.add_parser(
        "animate",
        help="the mechanism moving along a motion, as a GIF or MP4 (for slides)",
        description="Solve one motion and draw the mechanism at each sample (base, "
        "cylinders and pistons, universal joints, platform) as an animation in real time: "
        ".gif (Pillow, always available) or .mp4 (needs ffmpeg). "
        f"Default {ANIMATE_SAMPLES} frames (--samples N for more).",
    )
    add_model_options(animate)
    add_motion_options(  # this command's own default number of samples
        animate,
        samples_help=f"uniform samples, both ends included, one frame each (default "
        f"{ANIMATE_SAMPLES}, at most {MAX_FRAMES})",
    )
    add_condition_limit(animate)
    animate.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="FILE.gif|FILE.mp4",
        help="the animation, written complete or not at all; its suffix picks the format",
    )
    animate.set_defaults(run=run)


def ffmpeg_available() -> bool:
    """Whether matplotlib finds ffmpeg (needed for .mp4)."""
    from matplotlib import animation

    return bool(animation.writers.is_available("ffmpeg"))


def run(args: argparse.Namespace) -> int:
    if Path(args.output).is_dir():  # before its suffix: a folder has no format to guess
        raise UsageError(f"-o {args.output!r}: is a folder, expected a file name")
    suffix = Path(args.output).suffix.lower()
    if suffix not in FORMATS:
        raise UsageError(
            f"-o {args.output}: unknown format {suffix or '(no suffix)'!r}; expected .gif or .mp4"
        )
    if suffix == ".mp4" and not ffmpeg_available():
        raise UsageError(
            f"-o {args.output}: writing .mp4 needs ffmpeg, which is not installed "
            "(apt-get install ffmpeg); .gif works without it"
        )
    inputs = RunInputs.from_args(args, default_samples=ANIMATE_SAMPLES)
    manipulator, times, option = inputs.manipulator, inputs.times, inputs.sample_option()
    if not 2 <= len(times) <= MAX_FRAMES:
        raise UsageError(
            f"{option}: {len(times)} samples; an animation needs 2 to {MAX_FRAMES} frames"
        )
    with inputs.suggesting_fit():
        result = solve_motion(manipulator, inputs.motion, times, reactions=False, **inputs.options)
    points = mechanism_points(manipulator, result.joint_position)
    with tempfile.TemporaryDirectory(prefix="upu3-animate-") as folder:
        staged = Path(folder) / f"animation{suffix}"
        _render(points, result.time, staged)
        with open(staged, "rb") as source, open_output(args.output, "wb", option="-o") as sink:
            shutil.copyfileobj(source, sink)
    return 0


def _render(points: MechanismPoints, time: np.ndarray, path: Path) -> None:
    """Draw every frame and write the animation to ``path`` (.gif or .mp4)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    figure = plt.figure(figsize=(6.4, 5.6), dpi=80)
    axes = figure.add_subplot(projection="3d")
    every = np.concatenate(
        [points.base_joint.reshape(-1, 3), points.cylinder_end.reshape(-1, 3)]
        + [points.platform_joint.reshape(-1, 3)]
    )
    low, high = every.min(axis=0), every.max(axis=0)
    pad = 0.1 * float(np.max(high - low))
    axes.set_xlim(low[0] - pad, high[0] + pad)
    axes.set_ylim(low[1] - pad, high[1] + pad)
    axes.set_zlim(high[2] + pad, low[2] - pad)  # z0 points down: the base on top
    axes.set_box_aspect(tuple(high - low + 2 * pad))
    axes.set_xlabel("x0 [m]")
    axes.set_ylabel("y0 [m]")
    axes.set_zlabel("z0 [m], down")
    base = points.base_joint[0]
    axes.add_collection3d(Poly3DCollection([base], facecolor="0.7", alpha=0.4, edgecolor="0.3"))
    cylinders = [
        axes.plot([], [], [], color=LEG_COLOURS[leg], linewidth=7, label=f"cylinder {name}")[0]
        for leg, name in enumerate(LEG_NAMES)
    ]
    pistons = [axes.plot([], [], [], color="0.15", linewidth=3)[0] for _ in LEG_NAMES]
    joints = axes.plot([], [], [], "D", color="black", markersize=5)[0]
    platform = Poly3DCollection([points.platform_joint[0]], facecolor="#4a90d9", alpha=0.6)
    axes.add_collection3d(platform)
    title = axes.set_title("")
    axes.legend(loc="upper left", fontsize=8)

    def draw(k: int):
        for leg in range(3):
            line = np.stack([points.base_joint[k, leg], points.cylinder_end[k, leg]])
            cylinders[leg].set_data_3d(line[:, 0], line[:, 1], line[:, 2])
            line = np.stack([points.slider_joint[k, leg], points.platform_joint[k, leg]])
            pistons[leg].set_data_3d(line[:, 0], line[:, 1], line[:, 2])
        centres = np.concatenate([points.base_joint[k], points.platform_joint[k]])
        joints.set_data_3d(centres[:, 0], centres[:, 1], centres[:, 2])
        platform.set_verts([points.platform_joint[k]])
        title.set_text(f"3-UPU, t = {float(time[k]):.3f} s")
        return [*cylinders, *pistons, joints, platform, title]

    span = float(time[-1] - time[0])
    fps = max(1.0, (len(time) - 1) / span) if span > 0 else 10.0
    movie = animation.FuncAnimation(figure, draw, frames=len(time), blit=False)
    if path.suffix == ".gif":
        writer = animation.PillowWriter(fps=fps)
    else:
        writer = animation.FFMpegWriter(fps=fps)
    try:
        movie.save(str(path), writer=writer)
    finally:
        plt.close(figure)
