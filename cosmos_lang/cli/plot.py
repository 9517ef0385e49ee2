"""`cosmos plot`: recorded runs as pictures, one figure per recording."""

from __future__ import annotations

import argparse
import glob
import os
import sys
from pathlib import Path

from cosmos_lang.errors import CosmosError

DEFAULT_SUFFIX = ".png"

EPILOG = """\
where the figures go:
  without -o            beside each recording, as its name with .png: runs/a.npz -> runs/a.png
  -o FILE, 1 recording  FILE (its extension says the format: .png, .pdf, .svg)
  -o FILE, several      FILE's name, a dash, each recording's name, FILE's extension:
                          -o peg.png runs/a.npz runs/b.npz -> peg-a.png, peg-b.png
  -o DIR/ (or an existing folder)
                        into DIR, as each recording's name with .png: DIR/a.png, DIR/b.png
Two recordings whose figures would have the same name are refused before anything is written.

examples:
  cosmos plot runs/05_peg_in_hole-*.npz             every recorded run of the program, each beside its recording
  cosmos plot runs/05_peg_in_hole-*.npz -o peg.png  ... as peg.png (one run) or peg-<run>.png (several)
  cosmos plot runs/*.npz -o plots/                  every run, into plots/

exit codes: 0 every figure written, 2 a recording could not be read or a figure written (the others
are still plotted; each error is named)."""


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "plot",
        help="plot recorded runs (tool position, tracking error, forces, clearance)",
        description="Plot recordings written by `cosmos run` (or the REPL's `record`), one figure each: the tool "
        "position against the setpoint, the tracking error, the sensed force against the desired force on the "
        "force-controlled axes, and the clearance to each obstacle, with the segments' boundaries marked by their "
        "source lines.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("recordings", nargs="+", metavar="RECORDING", help="a .npz recording (several: one figure each)")
    parser.add_argument("-o", "--output", "--out", metavar="FILE|DIR/",
                        help="where the figure goes (see below; default: beside the recording, with .png)")
    parser.set_defaults(run=run)


def figure_paths(recordings: list[Path], output: str | None) -> list[Path]:
    """Where each recording's figure goes, by the rule `cosmos plot --help` states.

    Raises CosmosError, before anything is written, if two figures would get the same name.
    """
    if output is None:
        paths = [r.with_suffix(DEFAULT_SUFFIX) for r in recordings]
    elif output.endswith(("/", os.sep)) or Path(output).is_dir():
        paths = [Path(output) / r.with_suffix(DEFAULT_SUFFIX).name for r in recordings]
    elif len(recordings) == 1:
        paths = [Path(output)]
    else:
        out = Path(output)
        suffix = out.suffix or DEFAULT_SUFFIX
        paths = [out.with_name(f"{out.stem if out.suffix else out.name}-{r.stem}{suffix}") for r in recordings]
    seen: dict[Path, Path] = {}
    for recording, path in zip(recordings, paths):
        key = Path(os.path.abspath(path))
        if key in seen:
            raise CosmosError(f"{seen[key]} and {recording} would both be plotted to {path}",
                              hint="plot them into separate folders (-o DIR/), or one at a time")
        seen[key] = recording
    return paths


def _unique(recordings: list[str]) -> list[Path]:
    """The recordings in the order given, each once (a shell pattern and a name may both match one file)."""
    out, seen = [], set()
    for name in recordings:
        key = os.path.abspath(name)
        if key not in seen:
            seen.add(key)
            out.append(Path(name))
    return out


def _explain(recording: Path, error: CosmosError) -> str:
    if not recording.exists() and glob.has_magic(str(recording)):  # the shell passes a pattern that matched nothing
        return f"{error}\n  hint: no file matches this pattern; `cosmos run PROGRAM` records one (in runs/)"
    return str(error)


def run(args: argparse.Namespace) -> int:
    from cosmos_lang.plots.run_plot import plot_recording
    from cosmos_lang.recording.recording import load_recording

    recordings = _unique(args.recordings)
    if args.output is not None and (args.output.endswith(("/", os.sep)) and not Path(args.output).is_dir()):
        try:
            Path(args.output).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise CosmosError(f"cannot make the folder {args.output}: {exc.strerror or exc}") from None
    failed = 0
    for recording, figure in zip(recordings, figure_paths(recordings, args.output)):
        try:
            print(f"plot: {plot_recording(load_recording(recording), figure)}", flush=True)
        except CosmosError as error:
            failed += 1
            print(f"cosmos plot: error: {_explain(recording, error)}", file=sys.stderr, flush=True)
    if failed and len(recordings) > 1:
        print(f"cosmos plot: {failed} of {len(recordings)} recordings not plotted", file=sys.stderr)
    return 2 if failed else 0
