"""`cosmos run`: a program on the simulated PUMA, with a progress display, a summary and a recording."""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

from cosmos_lang.cli.common import (add_controller_options, add_plant_options, console, controller_from_args, input_problem,
                                   plant_from_args, print_compile_errors, say_if_calibrating, say_if_compiling)
from cosmos_lang.errors import CosmosError
from cosmos_lang.recording.files import Existing, check_destination, write_atomically

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
RUNS_DIR = Path("runs")
PLOT_FORMATS = (".png", ".pdf", ".svg")


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "run",
        help="run a program on the simulated arm and record it",
        description="Compile a .cos program and execute its plan with the operational-space controller on the "
        "simulated arm its `robot` statement names (default: the PUMA 560; headless). Prints progress, then a summary: one row per motion segment (source "
        "line, statement, outcome, duration, largest position error (on the position-controlled axes), largest force, smallest obstacle "
        "clearance), the expectations, and the totals. The run is recorded (every servo tick) whatever "
        "its outcome: by default to runs/<program>-<date>-<time>.npz in the current folder (-2, -3, ... added "
        "if two runs start in the same second). A recording is written whole or not at all, and never "
        "replaces another: an existing --record file is refused before the run unless --overwrite. The "
        "destinations of --record, --json and --plot are checked before the run starts. The first run after "
        "an install compiles the controller (about a minute; it says so).",
        epilog="exit codes: 0 the task succeeded, 1 it failed (a timeout, a guard, an expectation, a fault, "
        "`stop`), 2 the program does not compile, the command is misused, or --json/--plot could not be "
        "written, 130 interrupted (Ctrl-C, SIGTERM or SIGHUP: the run stops as it would at a fault and its "
        "recording is written; an interruption before the run starts writes nothing); 141 the output pipe "
        "closed. The recording is written in every case where the run started.",
    )
    parser.add_argument("file", metavar="FILE", help=".cos program")
    parser.add_argument("--record", metavar="FILE", help="write the recording here (.npz; default: runs/<program>-<date>-<time>.npz)")
    parser.add_argument("--overwrite", action="store_true", help="let --record replace an existing file (default: refuse)")
    parser.add_argument("--no-record", action="store_true", help="do not write a recording")
    parser.add_argument("--plot", metavar="FILE", help="also plot the run (PNG, PDF or SVG, from the file's extension)")
    parser.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    parser.add_argument("--realtime", action="store_true", help="pace the simulation at wall-clock speed")
    parser.add_argument("--speed", metavar="X", type=float, default=None,
                        help="pace the simulation at X simulated seconds per wall second (1 = real time; "
                        "default: as fast as it goes, or real time with --viz)")
    parser.add_argument("--viz", action="store_true",
                        help="watch the run live in Meshcat (a server on 127.0.0.1; its URL is printed); "
                        "paced to real time unless --speed says otherwise")
    parser.add_argument("--viz-wait", metavar="S", type=float, default=None,
                        help="with --viz, wait up to S seconds for a browser to open the view before the run starts "
                        "(default: 30 on a terminal, 0 otherwise)")
    parser.add_argument("--duration-limit", metavar="S", type=float, default=600.0,
                        help="stop a run that has not ended after S seconds of simulated time (default: 600)")
    add_plant_options(parser)
    add_controller_options(parser)
    parser.add_argument("-q", "--quiet", action="store_true", help="print only the outcome line (and errors)")
    parser.set_defaults(run=run)


def default_recording_path(program: Path) -> Path:
    """runs/<program>-<date>-<time>.npz; a name already taken becomes <...>-2.npz, -3, ... when written."""
    return RUNS_DIR / f"{program.stem}-{time.strftime('%Y%m%d-%H%M%S')}.npz"


def run(args: argparse.Namespace) -> int:
    from cosmos_lang.cli.progress import Progress
    from cosmos_lang.lang.api import compile_file
    from cosmos_lang.lang.source import CompileError

    program = Path(args.file)
    problem = input_problem(program)
    if problem:
        print(f"cosmos run: error: {problem}", file=sys.stderr)
        return EXIT_USAGE
    if args.speed is not None and not args.speed > 0:
        print(f"cosmos run: error: --speed must be > 0, got {args.speed}", file=sys.stderr)
        return EXIT_USAGE
    if not args.duration_limit > 0:
        print(f"cosmos run: error: --duration-limit must be > 0, got {args.duration_limit}", file=sys.stderr)
        return EXIT_USAGE
    try:
        plant_spec, seed = plant_from_args(args)
        model, observer_rad_s = controller_from_args(args)
    except CosmosError as error:
        print(f"cosmos run: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    try:
        plan = compile_file(program)
    except CompileError as error:
        print_compile_errors(error)
        return EXIT_USAGE
    from cosmos_lang.runtime.controller_choice import choose

    plan = replace(plan, controller=choose(plan.controller, plant_spec, model=model, observer_rad_s=observer_rad_s))
    record = _check_destinations(args, program)  # before the run: a bad path is found now, not after it
    from cosmos_lang.runtime.api import run_plan  # MuJoCo, pinocchio, numba: the slow imports
    from cosmos_lang.runtime.outcome import RunStatus

    out = console()
    if not args.quiet:
        say_if_compiling("run", plan.robot.model().dof, bool(plan.obstacles))
        say_if_calibrating("run", plan.controller)
    view = _live_view(plan, out) if args.viz else None
    try:  # from here on the view's server is closed however the run ends (a signal too)
        if view is not None:
            _wait_for_browser(view, args.viz_wait, out)
        speed = args.speed if args.speed is not None else (1.0 if view is not None else None)
        progress = Progress(plan, out, quiet=args.quiet)
        with progress:
            result, recording = run_plan(
                plan, record=record, existing=Existing.REPLACE if args.overwrite else Existing.NEXT_FREE,
                duration_limit_s=args.duration_limit,
                realtime=args.realtime, speed=speed, on_tick=progress.tick, on_print=progress.printed,
                observers=() if view is None else (view,), plant_spec=plant_spec, seed=seed,
            )
    finally:
        if view is not None:
            view.close()
    _report(args, program, result, record, view, out, plan)
    written = _write_outputs(args, result, recording, out)
    if not written:
        return EXIT_USAGE
    return {RunStatus.SUCCESS: EXIT_OK, RunStatus.FAILED: EXIT_FAILED, RunStatus.INTERRUPTED: EXIT_INTERRUPTED}[result.status]


def _check_destinations(args: argparse.Namespace, program: Path) -> Path | None:
    """The recording's path (None with --no-record), after checking that it and --json, --plot can be written."""
    record = None
    if not args.no_record:
        explicit = args.record is not None
        record = Path(args.record) if explicit else default_recording_path(program)
        existing = Existing.REFUSE if explicit and not args.overwrite else Existing.REPLACE
        check_destination(record, "--record" if explicit else "the recording", existing=existing,
                          hint_exists="--overwrite replaces it; or give another --record name (or none: runs/...)")
    if args.json:
        check_destination(args.json, "--json")
    if args.plot:
        if Path(args.plot).suffix.lower() not in PLOT_FORMATS:
            raise CosmosError(f"--plot {args.plot}: the format comes from the extension: one of {', '.join(PLOT_FORMATS)}")
        check_destination(args.plot, "--plot")
    return record


def _report(args, program: Path, result, record: Path | None, view, out, plan) -> None:
    from cosmos_lang.cli.debug import debug_requested
    from cosmos_lang.cli.summary import render_summary
    from cosmos_lang.runtime.outcome import RunStatus, outcome_line

    if not args.quiet:
        out.print(render_summary(result))
    status = {RunStatus.SUCCESS: "ok", RunStatus.FAILED: "FAILED", RunStatus.INTERRUPTED: "INTERRUPTED"}[result.status]
    if args.plant != "ideal" and not args.quiet:
        from cosmos_lang.runtime.controller_choice import describe

        out.print(f"plant: {args.plant}, seed {args.seed} (cosmos run --plant {args.plant} --seed {args.seed} runs it again, bit for bit); "
                  f"controller: {describe(plan.controller)}", soft_wrap=True)
    message = outcome_line(result, debug_requested(args), lambda text: print(text, file=sys.stderr))
    out.print(f"{program}: {status}: {message}", soft_wrap=True)
    if result.recording_path:
        path = result.recording_path
        taken = f"; {record} was written by another run meanwhile" if args.record and Path(path) != record else ""
        out.print(f"recording: {path}  (cosmos plot {path}){taken}", soft_wrap=True)
    if view is not None and result.recording_path:
        out.print(f"the live view closed with the run; watch it again: cosmos replay {result.recording_path}", soft_wrap=True)


def _write_outputs(args, result, recording, out) -> bool:
    """--json and --plot, after the run; a write that fails now is one line (the recording is kept)."""
    ok = True
    if args.json:
        text = json.dumps(result.to_dict(), indent=1, default=float)
        try:
            write_atomically(args.json, lambda f: f.write(text.encode("utf-8")))
        except CosmosError as exc:
            print(f"cosmos run: error: --json: {exc}", file=sys.stderr)
            ok = False
    if args.plot:
        from cosmos_lang.plots.run_plot import plot_recording

        try:
            out.print(f"plot: {plot_recording(recording, args.plot)}")
        except CosmosError as exc:
            print(f"cosmos run: error: --plot: {exc}", file=sys.stderr)
            ok = False
        except OSError as exc:
            print(f"cosmos run: error: --plot: {args.plot}: cannot write here ({exc.strerror})", file=sys.stderr)
            ok = False
    return ok


def _live_view(plan, out):
    """A live Meshcat view of `plan`, or None (said why) if it cannot start: the run goes on headless."""
    from cosmos_lang.viz.errors import VizError

    try:
        from cosmos_lang.viz.live import LiveView

        view = LiveView.start()
    except VizError as exc:
        print(f"cosmos run: the live view is off: {exc}\n  running headless", file=sys.stderr)
        return None
    try:
        view.show_plan(plan)
    except BaseException:  # a signal: the server goes now, not at exit
        view.close()
        raise
    out.print(f"Meshcat live view: {view.url}  (127.0.0.1 only)", soft_wrap=True)
    return view


def _wait_for_browser(view, wait_s: float | None, out) -> None:
    """Hold the start until a page shows the view (so it is seen from the start), or `wait_s` passes."""
    if wait_s is None:
        wait_s = 30.0 if sys.stdout.isatty() else 0.0
    if wait_s <= 0:
        return
    out.print(f"waiting up to {wait_s:g} s for a browser to open it (--viz-wait 0 starts at once)", soft_wrap=True)
    if not view.wait_for_browser(wait_s):
        out.print("no browser yet: starting; a page opened later catches up", soft_wrap=True)
