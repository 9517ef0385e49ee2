"""`cosmos sweep`: run a program many times, each trial on its own draw of the plant; its success rate and failure modes."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from cosmos_lang.cli.common import add_controller_options, console, input_problem, print_compile_errors, say_if_compiling
from cosmos_lang.errors import CosmosError

EXIT_OK, EXIT_USAGE, EXIT_INTERRUPTED = 0, 2, 130


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "sweep",
        help="a program's success rate over many trials on varied plants",
        description="Run a .cos program N times, trial i on its own draw of the plant (the realistic plant by\n"
        "default: model errors, encoder resolution, sensor noise and bias, delay; docs/plant.md) and of the\n"
        "program's tolerances (`vary`: a part's pose or friction, a frame, a const; docs/sweeps.md), and report\n"
        "how often it meets every `expect`: the success rate with its 95 % Wilson interval, the failure modes\n"
        "by source line and reason, and what each drawn quantity does to success (bins, and the boundary).\n"
        "Results go to --out DIR: trials.jsonl (one line per trial, written as it ends), trials.csv,\n"
        "summary.json, report.png, and failures/ (recordings of each failure mode's first trials, for\n"
        "cosmos replay and cosmos plot). A stopped sweep (Ctrl-C, SIGTERM, SIGHUP) keeps every finished\n"
        "trial; --resume DIR runs the others.",
        epilog="examples:\n"
        "  cosmos sweep programs/05_peg_in_hole.cos -n 200            200 trials on 200 realistic plants\n"
        "  cosmos sweep prog.cos -n 50 --jobs 1 --out sweeps/try      one trial at a time, in this process\n"
        "  cosmos sweep --resume sweeps/try                           run the trials a stopped sweep did not\n"
        "  cosmos sweep --rerun sweeps/try 17                         trial 17 again, alone, recorded\n"
        "exit codes: 0 the sweep ran every trial (whatever their outcomes), 2 bad input or misuse, "
        "130 interrupted (its finished trials are kept: --resume continues).",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("file", metavar="FILE", nargs="?", help=".cos program (not with --resume or --rerun)")
    parser.add_argument("-n", "--trials", metavar="N", type=int, default=100, help="how many trials (default: 100)")
    parser.add_argument("--jobs", metavar="J", type=int, default=None,
                        help="worker processes (default: one per core; 1 runs the trials in this process)")
    parser.add_argument("--seed", metavar="S", type=int, default=0,
                        help="the sweep's seed: trial i's plant and tolerances are drawn from (S, i) (default: 0)")
    parser.add_argument("--plant", metavar="PLANT", default="realistic",
                        help="the plant each trial draws: realistic (the default), a plant file (.toml, docs/plant.md), or ideal "
                        "(the controller's own model, exact sensors: then only the program's tolerances vary)")
    add_controller_options(parser)
    parser.add_argument("--ray", metavar="ADDRESS", nargs="?", const="",
                        help="run the trials on Ray: the cluster at ADDRESS (or RAY_ADDRESS), or without one a local Ray "
                        "started for the sweep; --jobs actors (default: one per CPU of the cluster). Needs the extra: "
                        "pip install 'cosmos-lang[ray]' (docs/sweeps.md)")
    parser.add_argument("--out", metavar="DIR", help="the sweep's folder, new or empty (default: sweeps/<program>-<date>-<time>)")
    parser.add_argument("--keep-failures", metavar="K", type=int, default=3,
                        help="recordings kept of each failure mode's first K trials (default: 3)")
    parser.add_argument("--resume", metavar="DIR", help="continue the sweep in DIR: run the trials it has not finished")
    parser.add_argument("--rerun", nargs=2, metavar=("DIR", "I"), help="run trial I of the sweep in DIR again, alone; "
                        "its recording goes to DIR/reruns/, and the row is compared with the sweep's")
    parser.add_argument("-q", "--quiet", action="store_true", help="print only the result line (and errors)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from cosmos_lang.lang.source import CompileError

    if args.jobs is not None and args.jobs < 1:
        raise CosmosError(f"--jobs must be >= 1, got {args.jobs}")
    if args.ray is not None:
        from cosmos_lang.sweeps.ray_backend import import_ray

        import_ray()  # missing: say so before anything is written
    jobs = args.jobs if args.jobs is not None else (0 if args.ray is not None else (os.cpu_count() or 1))
    try:
        if args.rerun:
            return _rerun(args)
        folder = _folder(args)
    except CompileError as error:
        print_compile_errors(error)
        return EXIT_USAGE
    return _sweep(args, folder, jobs)


def _folder(args: argparse.Namespace):
    from cosmos_lang.sweeps.runner import new_settings
    from cosmos_lang.sweeps.store import SweepFolder, default_folder

    if args.resume:
        if args.file or args.out:
            raise CosmosError("--resume DIR continues the sweep in DIR as it was started: give no program and no --out")
        return SweepFolder.open(args.resume)
    if not args.file:
        raise CosmosError("give a program to sweep (or --resume DIR, --rerun DIR I)", hint="cosmos sweep prog.cos -n 100")
    problem = input_problem(args.file)
    if problem:
        raise CosmosError(problem)
    settings = new_settings(args.file, args.trials, seed=args.seed, plant=args.plant, model=args.model,
                            observer=args.observer, keep_failures=args.keep_failures)
    return SweepFolder.create(Path(args.out) if args.out else default_folder(args.file), settings)


def _sweep(args: argparse.Namespace, folder, jobs: int) -> int:
    from cosmos_lang.sweeps.runner import run_sweep
    from cosmos_lang.sweeps.stats import wilson

    out = console()
    settings = folder.settings
    done_before = len(folder.rows())
    ray = args.ray is not None
    if not args.quiet:
        say_if_compiling("sweep")
        where = ("Ray" + (f" at {args.ray}" if args.ray else "")) if ray else f"{jobs} worker processes" if jobs > 1 else "this process"
        print(f"cosmos sweep: {settings.n} trials of {settings.program} on the {Path(settings.plant).stem} plant "
              f"(seed {settings.seed}), {done_before} done before; {where}; results in {folder.path}", file=sys.stderr, flush=True)

    terminal = out.is_terminal and not args.quiet
    progress = None
    if terminal:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        progress = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                            console=out, transient=True)
        task = progress.add_task("trials", total=settings.n, completed=done_before)
        progress.start()

    def on_row(row, rows) -> None:
        rate = wilson(sum(r.succeeded for r in rows.values()), len(rows))
        if progress is not None:
            progress.update(task, completed=len(rows), description=f"success {rate.describe()}")
        elif not args.quiet:
            what = row.outcome.value + ("" if row.succeeded else f" at line {row.line}: {row.reason}" if row.line else f": {row.reason}")
            print(f"trial {row.index} (seed {row.seed}): {what}; {len(rows)}/{settings.n} done, success {rate.describe()}",
                  flush=True)

    def on_start(session) -> None:
        if not args.quiet:
            how = "started" if session.started_here else "joined"
            print(f"cosmos sweep: Ray {how} in {session.start_s:.1f} s; {session.workers} workers", file=sys.stderr, flush=True)

    try:
        result = run_sweep(folder, jobs=jobs, on_row=on_row, backend="ray" if ray else "local", ray_address=args.ray or None,
                           on_start=on_start)
    finally:
        if progress is not None:
            progress.stop()
    _say_result(result, out)
    if result.interrupted:
        print(f"cosmos sweep: interrupted after {len(result.rows)} of {settings.n} trials; "
              f"`cosmos sweep --resume {folder.path}` runs the others", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_OK


def _say_result(result, out) -> None:
    summary = result.summary
    out.print(f"success: {result.success.describe()} of {result.settings.n} trials")
    for mode in summary.get("failure_modes", [])[:5]:
        where = f"line {mode['line']}" if mode["line"] is not None else "no line"
        kept = f" (recordings: {', '.join(Path(p).name for p in mode['recordings'])})" if mode["recordings"] else ""
        out.print(f"  {mode['count']} x {where}: {mode['reason']}{kept}")
    out.print(f"results: {result.folder}/ (summary.json, trials.csv, trials.jsonl, report.png, failures/)")


def _rerun(args: argparse.Namespace) -> int:
    from cosmos_lang.sweeps.runner import rerun
    from cosmos_lang.sweeps.store import SweepFolder

    folder_path, index_text = args.rerun
    if args.file or args.resume:
        raise CosmosError("--rerun DIR I runs one trial of the sweep in DIR: give no program and no --resume")
    try:
        index = int(index_text)
    except ValueError:
        raise CosmosError(f"--rerun DIR I: I is a trial's index, not {index_text!r}") from None
    folder = SweepFolder.open(folder_path)
    record = folder.path / "reruns" / f"trial-{index:05d}.npz"
    row, before = rerun(folder, index, record)
    out = console()
    out.print(f"trial {row.index} (seed {row.seed}): {row.outcome.value}"
              + ("" if row.succeeded else f" at line {row.line}: {row.reason} ({row.detail})"))
    if before is None:
        out.print("the sweep has not run this trial yet")
    else:
        out.print("the same run as in the sweep (bit for bit: every value of its row)" if row.same_run(before)
                  else f"NOT the same run as in the sweep: {before.to_json()} there, {row.to_json()} now")
    out.print(f"recording: {record.parent}/ (cosmos replay, cosmos plot)")
    return EXIT_OK if before is None or row.same_run(before) else 1
