"""The controller's kernels compiled before a run needs them: only those it needs, on two cores when the cache is cold.

numba compiles a kernel at its first call and caches it on disk (`cache=True`); a run on a cold cache (the
first after an install or an update) spends most of its time there, measured on a quiet 2-core machine:
the servo tick about 10 s, the parameter level about 7 s, the obstacle distances about 6 s. They are three
groups that share no compiled code, so with a second core a helper process compiles the others into the
cache while this one compiles the servo, and the run then loads them (`compile_ahead`). A program without
obstacles never calls the obstacle kernels (control/avoidance.py), so they are not compiled for it.

The helper is this module run as a program (`python -m cosmos_lang.control.precompile GROUP ... --robot R`);
it prints nothing and exits 0. Should it fail or not finish within `HELPER_DEADLINE_S`, the run compiles what
is missing itself, as it always did: slower, never wrong.
"""

from __future__ import annotations

import argparse
import importlib
import os
import subprocess
import sys
from enum import StrEnum
from pathlib import Path

import numpy as np

HELPER_DEADLINE_S = 900.0  # [s] far beyond a compile on a busy machine (about 2 min): only a wedged helper meets it


class KernelGroup(StrEnum):
    SERVO = "servo"  # the tick (servo_kernel_for(n))
    PARAMETERS = "parameters"  # J, Lambda, mu, p (velocity products, assemble_terms) and the joint-limit potential
    OBSTACLES = "obstacles"  # the FIRAS pairs and their torque, with the capsule-primitive distance


# (module, function) entry points per group, the dispatchers whose cache index says whether the group is compiled
ENTRIES = {
    KernelGroup.PARAMETERS: (("cosmos_lang.control.parameter_kernel", "assemble_terms"),
                             ("cosmos_lang.control.velocity_products", "velocity_product_tensor"),
                             ("cosmos_lang.control.avoidance_kernel", "joint_limit_torque")),
    KernelGroup.OBSTACLES: (("cosmos_lang.control.avoidance_kernel", "firas_pairs"),
                            ("cosmos_lang.control.avoidance_kernel", "firas_torque")),
}


def groups_for(obstacles: bool) -> tuple[KernelGroup, ...]:
    """The groups a run calls: every run the servo and the parameter level, the obstacle kernels if it has obstacles."""
    return (KernelGroup.SERVO, KernelGroup.PARAMETERS) + ((KernelGroup.OBSTACLES,) if obstacles else ())


def dispatchers(group: KernelGroup, n_joints: int) -> list:
    if group is KernelGroup.SERVO:
        from cosmos_lang.control.servo_kernel import servo_kernel_for

        return [servo_kernel_for(n_joints)]
    return [getattr(importlib.import_module(module), name) for module, name in ENTRIES[group]]


def cached(groups, n_joints: int) -> bool | None:
    """Whether numba's cache holds a compiled copy of every entry kernel of `groups` (None: cannot tell)."""
    try:
        for group in groups:
            for kernel in dispatchers(group, n_joints):
                cache = getattr(kernel, "_cache", None)
                if cache is None:  # NUMBA_DISABLE_JIT: plain Python, nothing compiles
                    continue
                # numba's own reading of its index: empty if missing, of another numba, or older than the source
                if not cache._cache_file._load_index():
                    return False
        return True
    except Exception:  # noqa: BLE001 - numba's cache internals changed: say nothing rather than fail
        return None


def compile_group(group: KernelGroup, arm) -> None:
    """Compile (or load from the cache) `group`'s kernels for `arm`, by the calls a run makes, on made-up data."""
    from cosmos_lang.control.avoidance import Avoidance
    from cosmos_lang.control.model_terms import ParameterEvaluator
    from cosmos_lang.setpoints import ControllerConfig

    config = ControllerConfig()
    low, high = np.asarray(arm.q_min, dtype=float), np.asarray(arm.q_max, dtype=float)
    q = np.where(np.isfinite(low) & np.isfinite(high), 0.5 * (low + high), 0.0)  # mid-range: no limit nearby
    if group is KernelGroup.SERVO:
        from numba import types

        kernel = dispatchers(group, arm.dof)[0]
        if hasattr(kernel, "compile"):  # the runtime passes every buffer as a contiguous float64 vector
            kernel.compile((types.float64[::1],) * kernel.py_func.__code__.co_argcount)
    elif group is KernelGroup.PARAMETERS:
        ParameterEvaluator(arm, config).evaluate(q)
        Avoidance(arm, [], config).torque(q, 0.0, None, np.zeros(arm.dof))
    else:
        from cosmos_lang.geometry import PlacedShape, Pose, Sphere
        from cosmos_lang.setpoints.obstacles import Obstacle

        at_the_tool = Obstacle("probe", (PlacedShape(Sphere(0.01)),), Pose(tuple(arm.tool_pose(q)[:3, 3] + [0.0, 0.0, 0.05])))
        avoidance = Avoidance(arm, [at_the_tool], config)
        terms = avoidance.evaluate(q, 0.0)
        avoidance.torque(q, 0.0, terms, np.zeros(arm.dof), np.zeros(arm.dof))


def _helper_command(groups, robot) -> list[str]:
    from cosmos_lang.robot.choice import RobotSource

    where = ["--robot", robot.name] if robot.source is RobotSource.BUILT_IN else ["--robot-file", str(robot.path)]
    return [sys.executable, "-m", "cosmos_lang.control.precompile", *[g.value for g in groups], *where]


_READY: set[tuple[KernelGroup, int]] = set()  # (group, joints) compiled or loaded in this process


def compile_ahead(params, robot, obstacles: bool) -> None:
    """Compile what a run of the arm `params` (with or without `obstacles`) will call and the cache lacks.

    `robot`: the arm's `robot.choice.RobotChoice`, for the helper process to build the same arm. With a
    second core and more than the servo to compile, the helper compiles the rest meanwhile. Once a group is
    ready in this process it is not looked at again (a sweep builds a run per trial).
    """
    n = params.dof
    wanted = [g for g in groups_for(obstacles) if (g, n) not in _READY]
    if not wanted:
        return
    cold = [g for g in wanted if cached([g], n) is False]
    _READY.update((g, n) for g in wanted if g not in cold)
    if not cold:
        return
    from cosmos_lang.robot.arm import Arm

    arm = Arm("none", params)  # the bare flange: the kernels' types do not depend on the tool
    others = [g for g in cold if g is not KernelGroup.SERVO]
    helper = None
    if others and KernelGroup.SERVO in cold and (os.cpu_count() or 1) > 1:
        try:
            helper = subprocess.Popen(_helper_command(others, robot), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL)
        except OSError:
            helper = None
    try:
        if KernelGroup.SERVO in cold:
            compile_group(KernelGroup.SERVO, arm)
        if helper is not None:
            try:
                helper.wait(timeout=HELPER_DEADLINE_S)
            except subprocess.TimeoutExpired:
                pass
        for group in others if helper is None or helper.returncode != 0 else ():
            compile_group(group, arm)
        _READY.update((g, n) for g in cold)
    finally:
        if helper is not None and helper.poll() is None:
            helper.kill()
            helper.wait()


def _main(argv: list[str] | None = None) -> int:
    from cosmos_lang.robot.arm import Arm
    from cosmos_lang.robot.choice import built_in, from_file

    parser = argparse.ArgumentParser(prog="python -m cosmos_lang.control.precompile",
                                     description="Compile the controller's kernels into numba's cache (the helper of compile_ahead).")
    parser.add_argument("groups", nargs="+", choices=[g.value for g in KernelGroup])
    arm_choice = parser.add_mutually_exclusive_group(required=True)
    arm_choice.add_argument("--robot", metavar="NAME")
    arm_choice.add_argument("--robot-file", metavar="FILE", type=Path)
    args = parser.parse_args(argv)
    robot = built_in(args.robot) if args.robot else from_file(args.robot_file)
    arm = Arm("none", robot.model())  # the bare flange: the kernels' types do not depend on the tool
    for group in args.groups:
        compile_group(KernelGroup(group), arm)
    return 0


if __name__ == "__main__":
    sys.exit(_main())
