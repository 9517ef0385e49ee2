"""`cosmos plot`: a recorded run as a picture."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "plot",
        help="plot a recorded run (tool position, tracking error, forces, clearance)",
        description="Plot a recording written by `cosmos run`: the tool position against the setpoint, the "
        "tracking error, the sensed force against the desired force on the force-controlled axes, and the "
        "clearance to each obstacle, with the segments' boundaries marked by their source lines.",
    )
    parser.add_argument("recording", metavar="RECORDING", help="a .npz recording")
    parser.add_argument("-o", "--output", metavar="FILE", help="image to write (PNG, PDF, SVG; default: the recording's name with .png)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from cosmos_lang.plots.run_plot import plot_recording
    from cosmos_lang.recording.recording import load_recording

    recording = load_recording(args.recording)
    output = Path(args.output) if args.output else Path(args.recording).with_suffix(".png")
    print(f"plot: {plot_recording(recording, output)}")
    return 0
