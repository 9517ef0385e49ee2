"""`plot_recording`: a run at a glance, from its recording alone.

Panels, sharing the time axis, with the segments' boundaries marked by their
source lines: the tool position against the setpoint; the tracking error;
the sensed force against the desired force on the axes that were ever
force-controlled (or the force's magnitude); the clearance to each obstacle.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosmos_lang.errors import RecordingError
from cosmos_lang.recording.recording import Recording

AXES = ("x", "y", "z", "rx", "ry", "rz")
COLORS = ("tab:red", "tab:green", "tab:blue")


def _segments(rec: Recording) -> list[tuple[float, int]]:
    """(start time, source line) of each stretch of ticks with the same instruction."""
    instruction = rec.instruction
    starts = np.flatnonzero(np.r_[True, instruction[1:] != instruction[:-1]])
    return [(float(rec.time_s[k]), int(rec.line[k])) for k in starts if instruction[k] >= 0]


def plot_recording(rec: Recording, path: str | Path) -> Path:
    """Write the figure to `path` (the format from its extension); returns the path."""
    import matplotlib

    matplotlib.use("Agg")  # headless: no display is ever needed
    import matplotlib.pyplot as plt

    if rec.ticks == 0:
        raise RecordingError("the recording holds no ticks: nothing to plot")
    t = rec.time_s
    force_axes = np.flatnonzero(np.any(rec.selection < 0.5, axis=0))
    has_obstacles = rec.clearance_m.shape[1] > 0
    rows = 3 + int(has_obstacles)
    fig, axes = plt.subplots(rows, 1, figsize=(11, 2.6 * rows), sharex=True, constrained_layout=True)
    title = Path(rec.meta.get("program", "run")).name
    fig.suptitle(f"{title}: {rec.meta.get('status', '?')} - {rec.meta.get('message', '')}", fontsize=10)

    ax = axes[0]
    for i, name in enumerate("xyz"):
        ax.plot(t, 1e3 * rec.position_m[:, i], color=COLORS[i], label=f"{name}")
        ax.plot(t, 1e3 * rec.desired_position_m[:, i], color=COLORS[i], linestyle="--", linewidth=0.8)
    ax.set_ylabel("tool point [mm]")
    ax.legend(loc="upper right", fontsize=8, title="measured; dashed: setpoint", title_fontsize=7, ncol=3)

    ax = axes[1]
    position_axes = rec.selection[:, :3] > 0.5
    error = np.where(position_axes, np.abs(rec.error[:, :3]), 0.0)
    ax.plot(t, 1e3 * np.linalg.norm(error, axis=1), color="black", label="position (position-controlled axes)")
    ax.set_ylabel("tracking error [mm]")
    twin = ax.twinx()
    twin.plot(t, np.degrees(np.linalg.norm(rec.error[:, 3:], axis=1)), color="tab:orange", linewidth=0.8)
    twin.set_ylabel("rotation error [deg]", color="tab:orange")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[2]
    if len(force_axes):
        for j, a in enumerate(force_axes):
            color = f"C{j}"
            unit = "N" if a < 3 else "N m"
            ax.plot(t, rec.wrench_frame[:, a], color=color, label=f"{AXES[a]} sensed [{unit}]")
            ax.plot(t, rec.desired_wrench[:, a], color=color, linestyle="--", linewidth=0.8, label=f"{AXES[a]} desired")
        ax.set_ylabel("force, compliance frame")
    else:
        ax.plot(t, np.linalg.norm(rec.wrench_world[:, :3], axis=1), color="black", label="|force|")
        ax.set_ylabel("sensed force [N]")
    ax.legend(loc="upper right", fontsize=8, ncol=2)

    if has_obstacles:
        ax = axes[3]
        names = rec.obstacle_names or [f"obstacle {k}" for k in range(rec.clearance_m.shape[1])]
        for k, name in enumerate(names):
            clearance = np.where(np.isfinite(rec.clearance_m[:, k]), 1e3 * rec.clearance_m[:, k], np.nan)
            ax.plot(t, clearance, label=name)
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.set_ylabel("clearance [mm]")
        ax.legend(loc="upper right", fontsize=8, ncol=3)

    for start, line in _segments(rec):
        for ax in axes:
            ax.axvline(start, color="0.6", linewidth=0.6, linestyle=":")
        axes[0].annotate(f"L{line}", (start, 1.0), xycoords=("data", "axes fraction"), fontsize=7, rotation=90,
                         va="top", ha="right", color="0.4")
    axes[-1].set_xlabel("time [s]")
    path = Path(path)
    try:
        fig.savefig(path, dpi=110)
    except (OSError, ValueError) as exc:
        raise RecordingError(f"cannot write the plot: {exc}", where=str(path)) from None
    finally:
        plt.close(fig)
    return path
