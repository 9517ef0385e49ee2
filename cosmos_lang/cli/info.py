"""`cosmos info`: the arm model as tables."""

from __future__ import annotations

import argparse

import numpy as np

from cosmos_lang.cli.common import add_model_options, console, load_models


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "info",
        help="print the arm model: joints, limits, timestep, configurations, tools",
        description="Print the arm model as read from its parameter file: joints with their limits, "
        "torque limits, rotor inertia and friction at the joint, the timestep, the named "
        "configurations and the tools.",
    )
    add_model_options(parser)
    parser.add_argument("--parity", action="store_true",
                        help="also build the plant (MuJoCo) and the controller's model (pinocchio) and compare them at "
                        "20 random configurations: tool pose, Jacobian, mass matrix, bias torque (docs/robots.md)")
    parser.set_defaults(run=run)


PLACEHOLDER_MASS_KG = 1e-3  # [kg] below this, a link's mass stands in for "none" (sim/puma560.toml, link1)


def _placeholder_masses(params) -> list[int]:
    """The joints (1-based) of the first link if its mass is a placeholder: negligible, and on its joint's axis.

    Only the first link qualifies: it turns about joint 1 alone, so a mass on that axis never enters
    the dynamics; a later link carries its mass along the joints before it.
    """
    link = params.links[0]
    com_in_joint_frame = link.X_body_frame @ np.array([*link.com_m, 1.0])  # the body turns about its z, the joint-1 axis
    on_axis = np.hypot(com_in_joint_frame[0], com_in_joint_frame[1]) < 1e-9
    return [1] if link.mass_kg < PLACEHOLDER_MASS_KG and on_axis else []


def _turn(quat_wxyz) -> str:
    """", turned A deg about AXIS" for a tool point's rotation (its axis named when it is one of the flange's)."""
    w, *xyz = quat_wxyz
    sin_half = float(np.linalg.norm(xyz))
    if sin_half < 1e-12:
        return ""
    axis = np.asarray(xyz) / sin_half
    angle = float(np.degrees(2.0 * np.arctan2(sin_half, w)))
    for k, name in enumerate("xyz"):
        if abs(abs(axis[k]) - 1.0) < 1e-9:
            return f", turned {angle * np.sign(axis[k]):.6g} deg about {name}"
    return f", turned {angle:.6g} deg about ({', '.join(f'{a:.4g}' for a in axis)})"


def run(args: argparse.Namespace) -> int:
    from rich.table import Table

    params, plant_params = load_models(args)
    tool = params.tool(args.tool)
    out = console()
    gravity = ", ".join(f"{g:g}" for g in params.gravity_m_s2)
    out.print(f"{params.name}  ({params.dof} revolute joints, {params.convention.value} DH)", style="bold")
    for label, value in (
        ("model file", params.source),
        ("timestep", f"{params.timestep_s * 1e3:g} ms, integrator {params.integrator}"),
        ("gravity", f"({gravity}) m/s^2"),
        ("tool", f"{tool.name}: {tool.description}"),
    ):
        out.print(f"{label:<12} {value}", soft_wrap=True)  # never break a path
    if args.parity:
        from cosmos_lang.plant.parity import parity_of  # MuJoCo and pinocchio load only when asked for
        from cosmos_lang.plant.scene import Scene
        from cosmos_lang.robot.arm import Arm

        report = parity_of(Scene(params=plant_params, tool=tool.name), Arm(tool.name, params))
        out.print(f"{'parity':<12} {report.summary()}", soft_wrap=True)
        if not report.ok:
            out.print(f"{'':<12} worst: {report.worst.quantity} {report.worst.value:.3g} (limit {report.worst.limit:g})")

    joints = Table(title="Joints (friction and rotor inertia as seen at the joint)", title_justify="left")
    rates = any(link.rate_limit_rad_s is not None for link in params.links)  # a column only where the file gives them
    for header in ("joint", "q min [deg]", "q max [deg]", *(["rate limit [deg/s]"] if rates else []), "torque limit [N m]",
                   "armature [kg m^2]", "viscous [N m s/rad]", "Coulomb [N m]", "link mass [kg]"):
        joints.add_column(header, justify="right", no_wrap=True)
    placeholders = _placeholder_masses(params)
    for i, link in enumerate(params.links, start=1):
        joints.add_row(
            str(i),
            f"{np.degrees(link.q_min_rad):g}",
            f"{np.degrees(link.q_max_rad):g}",
            *([] if not rates else ["-" if link.rate_limit_rad_s is None else f"{np.degrees(link.rate_limit_rad_s):g}"]),
            f"{link.torque_limit_Nm:g}",
            f"{link.armature_kgm2:.4f}",
            f"{link.viscous_Nms:.4f}",
            f"{link.coulomb_Nm:.4f}",
            f"{link.mass_kg:g}" + (" *" if i in placeholders else ""),
        )
    out.print(joints)
    for i in placeholders:
        out.print(f"* link {i}: {params.links[i - 1].mass_kg:g} kg is a placeholder for no mass. The published model gives "
                  f"link {i} none; a simulated body needs some (MuJoCo rejects a massless one), so a negligible mass sits "
                  f"on the joint-{i} axis. It changes nothing: link {i} only turns about that axis, so a mass on it feels "
                  "no gravity torque and adds no inertia (docs/model.md, \"The two fixes\").")

    configs = Table(title="Named configurations [deg]", title_justify="left")
    configs.add_column("name")
    for i in range(params.dof):
        configs.add_column(f"q{i + 1}", justify="right")
    for name, q in params.configurations_rad.items():
        configs.add_row(name, *(f"{v:g}" for v in np.round(np.degrees(q), 6)))
    out.print(configs)

    tools = Table(title="Tools (flange frame; the flange is the force/torque sensor)", title_justify="left")
    for header, justify in (("tool", "left"), ("mass [kg]", "right"), ("tool point [m]", "right"), ("description", "left")):
        tools.add_column(header, justify=justify)
    for t in params.tools.values():
        mass, _, _ = t.mass_properties()
        point = ", ".join(f"{v:g}" for v in t.T_flange_tool_point.position_m)
        turned = _turn(t.T_flange_tool_point.quat_wxyz)
        tools.add_row(t.name, f"{mass:g}", f"({point}){turned}", t.description)
    out.print(tools)
    return 0 if not args.parity or report.ok else 1
