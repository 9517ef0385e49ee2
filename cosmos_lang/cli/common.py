"""Options and helpers several subcommands share."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from cosmos_lang.errors import ModelError
from cosmos_lang.robot.params import BUILT_IN_ARMS, DEFAULT_ARM, ArmParams, built_in_params_path, load_arm_params

if TYPE_CHECKING:
    from rich.console import Console


def add_model_options(parser: argparse.ArgumentParser) -> None:
    arm = parser.add_mutually_exclusive_group()
    arm.add_argument("--robot", metavar="NAME", choices=sorted(BUILT_IN_ARMS),
                     help=f"a built-in arm: {', '.join(BUILT_IN_ARMS)} (default: {DEFAULT_ARM}; docs/robots.md)")
    arm.add_argument("--params", metavar="FILE", help="an arm's file instead: a parameter file (.toml, the format of "
                     "sim/puma560.toml), or a URDF (.urdf) or MJCF (.xml) with its sidecar (docs/robots.md)")
    parser.add_argument("--tool", default="none", help="tool on the flange: none, peg, probe, or one the arm's file "
                        "defines (the Panda's hand) (default: none)")


def add_robot_option(parser: argparse.ArgumentParser, what: str) -> None:
    """--robot NAME|FILE for a command that runs programs (`robot_from_args` reads it)."""
    parser.add_argument("--robot", metavar="ARM", default=None,
                        help=f"the arm {what}: a built-in one ({', '.join(BUILT_IN_ARMS)}) or an arm's file (a parameter "
                        f"file .toml, a URDF .urdf or an MJCF .xml with its sidecar; docs/robots.md) (default: {DEFAULT_ARM})")


def robot_from_args(args: argparse.Namespace):
    """The `RobotChoice` of --robot (None: not given); an unknown name or a missing file is a `ModelError`."""
    from cosmos_lang.robot.choice import built_in, from_file

    text = getattr(args, "robot", None)
    if text is None:
        return None
    if text in BUILT_IN_ARMS:
        return built_in(text)
    path = Path(text)
    if not path.suffix:
        raise ModelError(f"--robot: unknown robot {text!r}", hint=f"the built-in robots are {', '.join(BUILT_IN_ARMS)}; "
                         "or name an arm's file (docs/robots.md)")
    if not path.is_file():
        raise ModelError(f"--robot: no such file {text!r}", hint="name an arm's file, or a built-in robot: " + ", ".join(BUILT_IN_ARMS))
    choice = from_file(path)
    choice.models()  # read and checked now
    return choice


def add_plant_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--plant", metavar="PLANT", default="ideal",
        help="the simulated arm: ideal (the controller's own model, sensed exactly; the default), realistic "
        "(model errors, encoder resolution, F/T noise, bias and drift, one tick of delay, a tracked obstacle), "
        "or a plant file (.toml, docs/plant.md)",
    )
    parser.add_argument("--seed", metavar="N", type=int, default=0,
                        help="the seed of the plant's random effects (default: 0); the same seed gives the same run, bit for bit")


def add_controller_options(parser: argparse.ArgumentParser) -> None:
    """--model and --observer: what the controller adds off the ideal plant (runtime/controller_choice.py)."""
    parser.add_argument(
        "--model", metavar="MODEL", default="auto",
        help="the controller's model: identified (the arm's joint friction and weight measured first, in a few "
        "seconds of slow passes in a clear workspace) or nominal (the parameter file as it is); default: "
        "identified off the ideal plant, nominal on it (docs/plant.md)",
    )
    parser.add_argument(
        "--observer", metavar="RAD_S", default="auto",
        help="the controller's disturbance observer at this bandwidth [rad/s] (100 is a good start; at most 0.3 / servo "
        "period is used), or off (the default): it cancels torque the model misses, such as an unmodelled load "
        "(docs/plant.md)",
    )


def controller_from_args(args: argparse.Namespace):
    """(model, observer) of --model and --observer, checked (`runtime.controller_choice`); bad values are a `ModelError`."""
    from cosmos_lang.runtime.controller_choice import model_source, observer_bandwidth

    checked = []
    for option, value, check in (("--model", args.model, model_source), ("--observer", args.observer, observer_bandwidth)):
        try:
            checked.append(check(value))
        except ModelError as error:
            raise ModelError(f"{option}: {error.message}", hint=error.hint) from None
    return tuple(checked)


def plant_from_args(args: argparse.Namespace):
    """(PlantSpec, seed) of --plant and --seed; a bad plant is a `ModelError` (file, key, hint)."""
    from cosmos_lang.plant.plant_spec import load_plant_spec

    if args.seed < 0:
        raise ModelError(f"--seed must be >= 0, got {args.seed}")
    return load_plant_spec(args.plant), args.seed


def load_models(args: argparse.Namespace) -> tuple[ArmParams, ArmParams]:
    """(the controller's model, the plant's) of --robot or --params: one parameter file gives both; a URDF or MJCF
    description gives pinocchio's reading and MuJoCo's (robot/choice.py), which the parity check compares."""
    robot = getattr(args, "robot", None)
    if robot or args.params is None or Path(args.params).suffix.lower() == ".toml":
        params = load_arm_params(built_in_params_path(robot) if robot else args.params)
        models = (params, params)
    else:
        from cosmos_lang.robot.choice import from_file

        path = Path(args.params)
        if not path.is_file():
            raise ModelError(f"no arm's file '{args.params}'", path=path, hint="give the path of a .toml, .urdf or .xml file")
        models = from_file(path, args.params).models()
    models[0].tool(args.tool)  # an unknown tool is reported before any work
    return models


def load_params(args: argparse.Namespace) -> ArmParams:
    """The controller's model of --robot or --params (`load_models`)."""
    return load_models(args)[0]


def console() -> "Console":
    """A console for tables. Markup is off: our units are written in [brackets]."""
    from rich.console import Console  # here, not at the top: a command that prints no table does not pay rich's import

    out = Console(markup=False, highlight=False)
    # Wide enough for the tables when output goes to a file or a pipe (rich assumes 80 there).
    return out if out.is_terminal else Console(markup=False, highlight=False, width=160)


COMPILING = ("compiling the controller's kernels (first run after an install or an update; about 15 s on two cores, "
             "more on a busy machine)")


def say_if_compiling(command: str, n_joints: int = 6, obstacles: bool = True) -> None:
    """Before the controller's first use: say on stderr that it will compile first, if it will (numba's cache
    lacks a kernel that an arm of `n_joints` joints, with or without `obstacles`, calls: control/precompile.py)."""
    from cosmos_lang.control.precompile import cached, groups_for

    if cached(groups_for(obstacles), n_joints) is False:
        print(f"cosmos {command}: {COMPILING}...", file=sys.stderr, flush=True)


CALIBRATING = ("calibrating the arm first (--model identified): its joints' friction and its weight, from slow passes "
               "at 5 poses in a clear workspace, about 33 s of simulated time")


def say_if_calibrating(command: str, config) -> None:
    """Before a run whose controller identifies its model: say so on stderr (it takes a few seconds)."""
    if config.identify_model:
        print(f"cosmos {command}: {CALIBRATING}...", file=sys.stderr, flush=True)


def print_compile_errors(error) -> None:
    """A `CompileError` on stderr, each of its errors if it is a `CompileErrors` (file:line:col, caret, hint)."""
    print("\n".join(e.format() for e in getattr(error, "errors", [error])), file=sys.stderr)


def input_problem(path: str | Path) -> str | None:
    """What is wrong with `path` as a program to read (the compiler's own words), or None if it is a regular file.

    Said before any slow import: a directory, /dev/null or a FIFO is refused at once (a FIFO would block)."""
    from cosmos_lang.lang.files import unreadable_reason

    reason = unreadable_reason(path)
    return None if reason is None else f"cannot read {path}: {reason}"
