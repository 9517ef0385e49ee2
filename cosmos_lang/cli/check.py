"""`cosmos check` and `cosmos compile`: a program's errors, or its plan, without simulating."""

from __future__ import annotations

import argparse
import json
import sys
from cosmos_lang.wording import counted

from cosmos_lang.cli.common import input_problem
from cosmos_lang.recording.files import check_destination, write_atomically

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


def add_parser(commands) -> None:
    check = commands.add_parser(
        "check",
        help="parse and check programs without simulating",
        description="Parse and check .cos programs: syntax, names, units, types, and the static checks "
        "against the robot and its world (reach, joint limits, obstacles' influence, compliance "
        "selections, timeouts, include cycles). Prints every error found, as "
        "FILE:LINE:COL: error: message, the line with a caret under the spot, and a hint.",
        epilog="exit codes: 0 no errors, 1 a program has errors, 2 usage error (e.g. no such file).",
    )
    check.add_argument("files", nargs="+", metavar="FILE", help=".cos program(s) to check")
    check.add_argument("--json", action="store_true", help="print the errors as JSON (a list per file), for editors and tools")
    check.add_argument("-q", "--quiet", action="store_true", help="print only errors, not the 'ok' lines")
    check.set_defaults(run=run_check)

    compile_ = commands.add_parser(
        "compile",
        help="compile a program to its plan and print it",
        description="Compile a .cos program to the plan the runtime executes: one line per instruction "
        "(motion segments, captures, branches, expectations) with the source line it came from, "
        "or the whole plan as JSON with --json.",
        epilog="exit codes: 0 compiled, 1 the program has errors, 2 usage error (no such file, OUT cannot be written).",
    )
    compile_.add_argument("file", metavar="FILE", help=".cos program")
    compile_.add_argument("--json", action="store_true", help="print the plan as JSON (SI units; poses as position + quaternion wxyz)")
    compile_.add_argument("-o", "--output", metavar="OUT", help="write to OUT instead of standard output")
    compile_.set_defaults(run=run_compile)


def _compile(path: str):
    """(plan, None) or (None, errors) for one file; a missing file is a usage error (None, None)."""
    from cosmos_lang.lang.api import compile_file
    from cosmos_lang.lang.source import CompileError, CompileErrors

    try:
        return compile_file(path), None
    except CompileErrors as errors:
        return None, errors.errors
    except CompileError as error:
        return None, [error]


def run_check(args: argparse.Namespace) -> int:
    problems = [p for p in map(input_problem, args.files) if p]
    if problems:
        for problem in problems:
            print(f"cosmos check: error: {problem}", file=sys.stderr)
        return EXIT_USAGE
    report, failed = {}, False
    for path in args.files:
        plan, errors = _compile(path)
        report[path] = [e.to_dict() for e in errors or []]
        if errors:
            failed = True
            if not args.json:
                print("\n".join(e.format() for e in errors), file=sys.stderr)
                print(f"{path}: {counted(len(errors), 'error')}", file=sys.stderr)
        elif not args.json and not args.quiet:
            print(f"{path}: ok ({counted(len(plan.instructions), 'instruction')}, {counted(len(plan.segments()), 'motion segment')})")
    if args.json:
        print(json.dumps({"files": [{"file": f, "errors": e} for f, e in report.items()]}, indent=1))
    return EXIT_ERRORS if failed else EXIT_OK


def run_compile(args: argparse.Namespace) -> int:
    from cosmos_lang.lang.listing import listing

    problem = input_problem(args.file)
    if problem:
        print(f"cosmos compile: error: {problem}", file=sys.stderr)
        return EXIT_USAGE
    if args.output:
        check_destination(args.output, "-o")  # a CosmosError: printed by main, exit 2
    plan, errors = _compile(args.file)
    if errors:
        print("\n".join(e.format() for e in errors), file=sys.stderr)
        return EXIT_ERRORS
    text = plan.to_json() if args.json else listing(plan)
    if args.output:
        write_atomically(args.output, lambda out: out.write((text + "\n").encode("utf-8")))
    else:
        print(text)
    return EXIT_OK
