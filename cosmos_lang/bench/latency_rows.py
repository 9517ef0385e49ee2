"""Bench rows for what a user waits for before the arm moves: the first run's compile, `cosmos check`, the
parameter level against pinocchio's own floor. Each is a ratio to a floor measured in the same run.

The targets are the speed issue's, written as ratios from its figures (a quiet 2-core machine):
a first run within 15 s where a warm run took 4.3 s; `cosmos check` of a 25-line program within 0.5 s where
`cosmos --version` took 0.46 s; 10,000 `move to` statements checked within 2 s where Lark's LALR parse of
the same text (without positions) takes about 1.8 s, and linear in the program's size; a parameter
evaluation within twice pinocchio's computeAllTerms plus one 6x6 inverse.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from cosmos_lang.bench.suite import PROGRAM, BenchRow, median_us

FIRST_RUN_X = 15.0 / 4.3
CHECK_X = 0.5 / 0.46
BIG_CHECK_X = 2.0 / 1.8
LINEAR_X = 1.1  # the 10,000-statement check over ten times the 1,000-statement one: within 10 % of linear
PARAMETERS_X = 2.0

SHORT_PROGRAM = """\
# A short program of the usual kind (25 lines, as programs/01): frames, moves, a joint move, expectations.
tool peg
start at qdown

frame down = rotx(180 deg)
frame a = trans(600 mm, -300 mm, 350 mm) * down
frame b = trans(600 mm, 0 mm, 350 mm) * down
frame c = trans(450 mm, -150 mm, 250 mm) * down
obstacle post cylinder radius 30 mm length 300 mm at trans(450 mm, 250 mm, 300 mm)

move to a speed 200 mm/s
expect distance to a < 2 mm

move to b speed 100 mm/s profile smooth
expect distance to b < 2 mm

go to c
expect distance to c < 2 mm

repeat 2 {
    move to a speed 150 mm/s
    move to c speed 150 mm/s
}
move joints to qn
print "done"
"""


def as_installed() -> dict:
    """The environment of a command as a user's install runs it: with its bytecode compiled (pip compiles it
    at install time; an editable install writes it at the first import), which PYTHONDONTWRITEBYTECODE, set
    on some machines, would otherwise make every command compile again from source (0.1 s of `cosmos check`)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    package = Path(__file__).resolve().parents[1]  # cosmos_lang/
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(package)],
                   capture_output=True, env=env)  # (a read-only install has its bytecode already)
    return env


def _cosmos(*args: str, env: dict | None = None, cwd: str | None = None) -> float:
    """Wall time [s] of one `cosmos ARGS` in a fresh interpreter, as installed; a failure is a bench error."""
    env = as_installed() if env is None else env
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "cosmos_lang.cli.main", *args], capture_output=True, text=True,
                          env=env, cwd=cwd)
    wall = time.perf_counter() - start
    if done.returncode not in (0,):
        raise RuntimeError(f"`cosmos {' '.join(args)}` exited {done.returncode}: {done.stderr.strip()[-500:]}")
    return wall


def _best(fn, repeats: int) -> float:
    """The least of `repeats` timings: a latency's floor on a shared machine is its fastest run."""
    return min(fn() for _ in range(repeats))


def big_program(statements: int) -> str:
    """`statements` straight-line moves between reachable poses of the PUMA over the table (a fixed draw)."""
    rng = np.random.default_rng(16)
    lines = ["tool peg", "start at qdown", "frame down = rotx(180 deg)"]
    for x, y, z in zip(rng.uniform(450, 650, statements), rng.uniform(-300, 300, statements), rng.uniform(250, 400, statements)):
        lines.append(f"move to trans({x:.0f} mm, {y:.0f} mm, {z:.0f} mm) * down speed 200 mm/s")
    return "\n".join(lines) + "\n"


def first_run_rows() -> list[BenchRow]:
    """`cosmos run` of the bench's task program on an empty numba cache, then again on the cache it filled."""
    with tempfile.TemporaryDirectory(prefix="cosmos-bench-") as folder:
        program = Path(folder) / "bench.cos"
        program.write_text(PROGRAM, encoding="utf-8")
        env = {**as_installed(), "NUMBA_CACHE_DIR": str(Path(folder) / "numba-cache")}
        cold = _cosmos("run", str(program), "--no-record", "--quiet", env=env, cwd=folder)
        warm = _best(lambda: _cosmos("run", str(program), "--no-record", "--quiet", env=env, cwd=folder), 2)
    return [
        BenchRow("first cosmos run after an install (the task program below, an empty numba cache)", cold, "s", cold / warm,
                 f"<= {FIRST_RUN_X:.1f}x a warm run", bool(cold <= FIRST_RUN_X * warm), floor="a warm run"),
        BenchRow("  the warm run of the same program (the floor)", warm, "s", None),
    ]


def check_rows(repeats: int, statements: int = 10_000) -> list[BenchRow]:
    """`cosmos check` of a short program against `cosmos --version`; of `statements` moves against Lark alone."""
    from cosmos_lang.lang.parsing.tables import bare_lalr

    with tempfile.TemporaryDirectory(prefix="cosmos-bench-") as folder:
        short, big, tenth = Path(folder) / "short.cos", Path(folder) / "big.cos", Path(folder) / "tenth.cos"
        short.write_text(SHORT_PROGRAM, encoding="utf-8")
        text = big_program(statements)
        big.write_text(text, encoding="utf-8")
        tenth.write_text(big_program(statements // 10), encoding="utf-8")
        env = as_installed()
        version = _best(lambda: _cosmos("--version", env=env), repeats)
        check = _best(lambda: _cosmos("check", str(short), env=env), repeats)
        empty = Path(folder) / "empty.cos"
        empty.write_text("tool peg\n", encoding="utf-8")
        check_big = _cosmos("check", str(big), env=env)
        check_tenth = _best(lambda: _cosmos("check", str(tenth), env=env), 2)
        check_empty = _best(lambda: _cosmos("check", str(empty), env=env), 2)
    lark = bare_lalr()
    parses = []
    for _ in range(3):
        start = time.perf_counter()
        lark.parse(text)
        parses.append(time.perf_counter() - start)
    lark_s = min(parses)
    growth = (check_big - check_empty) / (10 * (check_tenth - check_empty))  # the statements' share, start-up aside
    return [
        BenchRow(f"cosmos check of a {SHORT_PROGRAM.count(chr(10))}-line program", check, "s", check / version,
                 f"<= {CHECK_X:.2f}x cosmos --version", bool(check <= CHECK_X * version), floor="cosmos --version"),
        BenchRow("  cosmos --version (the floor)", version, "s", None),
        BenchRow(f"cosmos check of {statements:,} `move to` statements", check_big, "s", check_big / lark_s,
                 f"<= {BIG_CHECK_X:.2f}x Lark alone", bool(check_big <= BIG_CHECK_X * lark_s), floor="Lark alone"),
        BenchRow("  Lark's LALR parse of the same text alone (the floor)", lark_s, "s", None),
        BenchRow(f"  its time beyond an empty program's over ten times that of {statements // 10:,} statements (1 = linear)", growth, "x", None,
                 f"<= {LINEAR_X:g}", bool(growth <= LINEAR_X)),
    ]


def parameter_rows(repeats: int) -> list[BenchRow]:
    """One parameter evaluation (J, Lambda, mu, p; no obstacles) against pinocchio's computeAllTerms + a 6x6 inverse."""
    import pinocchio as pin

    from cosmos_lang.control.osc import OperationalSpaceController
    from cosmos_lang.robot.arm import Arm
    from cosmos_lang.setpoints import ControllerConfig

    arm = Arm("peg")
    controller = OperationalSpaceController(arm, ControllerConfig())
    q, v = arm.named("qn") + 0.1, np.full(arm.dof, 0.1)
    data = arm.model.createData()
    M6 = np.eye(6) + 0.1

    def floor() -> None:
        pin.computeAllTerms(arm.model, data, q, v)
        np.linalg.inv(M6)

    floor()  # warm
    ours, base = median_us(lambda: controller.evaluate_parameters(q), 500, repeats), median_us(floor, 500, repeats)
    return [
        BenchRow("one parameter evaluation (J, Lambda, mu, p, N)", ours, "us", ours / base,
                 f"<= {PARAMETERS_X:g}x the floor", bool(ours <= PARAMETERS_X * base), floor="computeAllTerms + inv"),
        BenchRow("  pinocchio's computeAllTerms and one 6x6 inverse (the floor)", base, "us", None),
    ]
