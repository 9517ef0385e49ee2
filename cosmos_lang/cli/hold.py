"""`cosmos hold`: the arm holding a configuration under gravity compensation."""

from __future__ import annotations

import argparse
import math

import numpy as np

from cosmos_lang.cli.common import add_model_options, console, load_models
from cosmos_lang.errors import CosmosError


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "hold",
        help="simulate the arm holding a configuration under gravity compensation",
        description="Release the simulated arm at rest in a named configuration and command the "
        "controller model's gravity torque every timestep; print how far each joint drifted (in degrees, as "
        "`cosmos info` gives the joints). "
        "If the model inside the controller matches the plant, the drift stays near zero.",
    )
    parser.add_argument("configuration", nargs="?", default="qn", help="named configuration (default: qn)")
    parser.add_argument("--seconds", type=float, default=2.0, help="simulated time [s] (default: 2)")
    parser.add_argument("--no-friction", action="store_true", help="build the plant without joint friction")
    parser.add_argument("--timestep", type=float, metavar="S", help="plant timestep [s] (default: from the model)")
    add_model_options(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from rich.table import Table

    from cosmos_lang.plant import Plant, Scene
    from cosmos_lang.robot.arm import Arm
    from cosmos_lang.runtime.gravity_hold import hold_with_gravity_compensation

    if not (math.isfinite(args.seconds) and args.seconds > 0):
        raise CosmosError(f"--seconds must be a finite time > 0, got {args.seconds:g}")
    if args.timestep is not None and not (math.isfinite(args.timestep) and args.timestep > 0):
        raise CosmosError(f"--timestep must be a finite time > 0, got {args.timestep:g}")
    params, plant_params = load_models(args)
    q = params.configuration(args.configuration)
    plant = Plant(Scene(params=plant_params, tool=args.tool, friction=not args.no_friction, timestep_s=args.timestep))
    arm = Arm(tool=args.tool, params=params)
    result = hold_with_gravity_compensation(plant, arm, q, args.seconds)

    out = console()
    friction = "off" if args.no_friction else "on"
    out.print(
        f"held {args.configuration} for {result.duration_s:g} s of simulated time "
        f"(timestep {plant.timestep_s * 1e3:g} ms, friction {friction}, tool {args.tool})"
    )
    # one unit for every angle, as `cosmos info` and the language write joints: degrees
    table = Table(title="Joint drift under gravity compensation [deg]", title_justify="left")
    table.add_column("joint", justify="right")
    table.add_column("q start [deg]", justify="right")
    table.add_column("q final - q start [deg]", justify="right")
    for i, (q0, e) in enumerate(zip(result.q_start_rad, result.final_error_rad), start=1):
        table.add_row(str(i), f"{np.degrees(q0):g}", f"{np.degrees(e):+.3e}")
    out.print(table)
    out.print(f"largest drift of any joint over the run: {np.degrees(result.max_error_rad):.3e} deg")
    return 0
