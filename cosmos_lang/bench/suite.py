"""Benchmarks: medians over repeats, each also as a ratio to its floor (one bare mj_step of the same model unless named).

The machines are shared and noisy, so every figure is measured in the same
run as the bare step it is divided by.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from cosmos_lang.bench.contact_scene import contact_task_costs
from cosmos_lang.bench.peer import PeerOSC
from cosmos_lang.control.osc import OperationalSpaceController, setpoint_row
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.plant import Plant, Scene
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime.two_rate import run_two_rate
from cosmos_lang.setpoints.compliance import Compliance
from cosmos_lang.setpoints import CartesianSample, CartesianTable, ControllerConfig, MotionLimits, StraightLine
from cosmos_lang.wording import counted

TOOL = "peg"
LOOP_X = 3.0  # one simulated ms of the controller loop, as a multiple of mj_step (the speed issue's target)
PROGRAM_X = 1.3  # one simulated ms of a task program under cosmos run, as a multiple of the loop alone
Q_START = np.radians([0, 45, -160, 0, 45, 0])


@dataclass(frozen=True)
class BenchRow:
    name: str
    value: float  # median over repeats
    unit: str
    ratio: float | None  # value / its floor, both measured in this run
    target: str = ""
    met: bool | None = None
    floor: str = "mj_step"  # what `ratio` divides by: a bare mj_step of the same model unless named


def median_us(fn, calls: int, repeats: int) -> float:
    """The median over `repeats` of fn's time per call [us], `calls` calls each."""
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - start) / calls * 1e6)
    return statistics.median(samples)


def ten_second_task(arm: Arm, q_start_rad=Q_START) -> CartesianTable:
    """Five 2 s legs of straight-line moves between two poses 15 cm and 20 deg apart, from `q_start_rad`'s tool pose."""
    start = Pose.from_matrix(arm.tool_pose(q_start_rad))
    other = Pose((start.position_m[0] + 0.1, start.position_m[1] + 0.1, start.position_m[2] - 0.05), start.quat_wxyz) @ Pose(
        (0, 0, 0), (np.cos(np.radians(10)), np.sin(np.radians(10)), 0.0, 0.0)
    )
    legs, t0 = [], 0.0
    for k in range(5):
        a, b = (start, other) if k % 2 == 0 else (other, start)
        move = StraightLine(a, b, MotionLimits(0.15, 0.6, 0.5, 2.0))
        times = np.arange(0.0, 2.0, 0.001)
        table = move.tabulate(times)
        legs.append((t0 + times, table))
        t0 += 2.0
    return CartesianTable(
        np.concatenate([t for t, _ in legs]),
        np.concatenate([tb.positions_m for _, tb in legs]),
        np.concatenate([tb.rotations for _, tb in legs]),
        np.concatenate([tb.velocities for _, tb in legs]),
        np.concatenate([tb.accelerations for _, tb in legs]),
    )


def run_bench(repeats: int = 7, task_repeats: int = 5, robot: str | None = None, only: str | None = None) -> list[BenchRow]:
    """Every row (`only`: one of ROW_GROUPS); `robot` another built-in arm (the Panda: the controller's rows, from
    its ready pose; the task program, contact, sweep and latency rows are the PUMA's and are left out)."""
    if only == "latency":
        from cosmos_lang.bench.editor_rows import editor_rows
        from cosmos_lang.bench.latency_rows import check_rows, first_run_rows, parameter_rows

        return first_run_rows() + check_rows(max(3, repeats)) + parameter_rows(repeats) + editor_rows()
    from cosmos_lang.robot.params import built_in_params_path, load_arm_params

    params = load_arm_params(built_in_params_path(robot)) if robot is not None else load_arm_params()
    q_start = Q_START if robot is None else params.configuration("ready" if "ready" in params.configurations_rad else "qdown")
    arm = Arm(TOOL, params)
    plant = Plant(Scene(params=params, tool=TOOL))
    controller = OperationalSpaceController(arm, ControllerConfig())
    plant.reset(q_start)
    model, data = plant.model, plant.mujoco_data
    T = arm.tool_pose(q_start)
    row = setpoint_row(CartesianSample(T[:3, 3], T[:3, :3], np.zeros(6), np.zeros(6)))
    q, qd = plant.q, np.full(arm.dof, 0.1)
    terms = controller.evaluate_parameters(q)
    out = np.empty(controller.layout.OUT_SIZE)
    run_two_rate(plant, controller, ten_second_task(arm, q_start), 0.05)  # compile and warm up

    scratch = mujoco.MjData(model)  # the bare step runs on a copy: it is a measurement, not the plant
    mujoco.mj_copyData(scratch, model, data)
    step_us = median_us(lambda: mujoco.mj_step(model, scratch), 2000, repeats)
    wrench, compliance, state = np.zeros(6), controller.compliance_row(Compliance.position()), controller.new_state()
    servo_us = median_us(lambda: controller.servo_row(terms, q, qd, wrench, row, compliance, state, wrench, out), 2000, repeats)
    param_us = median_us(lambda: controller.evaluate_parameters(q), 500, repeats)

    task = ten_second_task(arm, q_start)
    full_ms, rtf = [], []
    for _ in range(task_repeats):
        plant.reset(q_start)
        start = time.perf_counter()
        run_two_rate(plant, controller, task, 10.0)
        wall = time.perf_counter() - start
        full_ms.append(wall / 10_000 * 1e6)
        rtf.append(10.0 / wall)
    full_us = statistics.median(full_ms)

    peer = PeerOSC(plant, "tool_point")
    goal_p, goal_R = T[:3, 3].copy(), T[:3, :3].copy()

    def peer_millisecond() -> None:
        plant.step(peer.torque(goal_p, goal_R))

    plant.reset(q_start)
    peer_us = median_us(peer_millisecond, 2000, repeats)
    rtf_median = statistics.median(rtf)
    rows = [
        BenchRow("bare mj_step of the same model (the unit)", step_us, "us", 1.0),
        BenchRow("one servo tick (pose estimator + compiled servo)", servo_us, "us", servo_us / step_us),
        BenchRow("one parameter evaluation", param_us, "us", param_us / step_us),
        BenchRow(
            "one simulated ms, the controller loop alone (servo + parameters at 1/4 + physics), 10 s task",
            full_us,
            "us",
            full_us / step_us,
            f"<= {LOOP_X:g}x mj_step and faster than the peer",
            bool(full_us <= LOOP_X * step_us and full_us < peer_us),
        ),
        BenchRow("peer: Python OSC recomputing with MuJoCo functions, one simulated ms", peer_us, "us", peer_us / step_us),
        BenchRow("speed-up over the peer", peer_us / full_us, "x", None),
        BenchRow("real-time factor of the 10 s task (reported: the machine's load sets it)", rtf_median, "sim s / wall s", None),
    ]
    from cosmos_lang.bench.sweep_rows import sweep_rows  # (a module of its own: it imports the sweeps)

    if robot is not None:
        return rows
    rows += contact_rows(max(3, repeats // 2)) + program_rows(step_us, full_us, max(3, task_repeats // 2)) + sweep_rows()
    return rows if only == "controller" else rows + run_bench(repeats, task_repeats, robot, only="latency")


# A task program as `cosmos run` executes it: guarded approach, a 10 N press, a slide (as programs/04).
PROGRAM = """tool probe
start at qdown
fixture table box size(500 mm, 700 mm, 40 mm) at trans(550 mm, -150 mm, 230 mm)
frame surface = trans(500 mm, -300 mm, 250 mm) * rotx(180 deg)
guard force < 40 N
move to surface * trans(0 mm, 0 mm, -50 mm) speed 200 mm/s
move to surface * trans(0 mm, 0 mm, 20 mm) speed 20 mm/s until force z in surface > 3 N as touched
comply in surface with z force 10 N limit 20 mm/s {
    wait 1 s
    move by trans(0 mm, 200 mm, 0 mm) in world speed 50 mm/s profile smooth
}
depart 50 mm
"""


def program_rows(step_us: float, loop_us: float, repeats: int) -> list[BenchRow]:
    """The interpreter around the controller: conditions, guards, checks and the recorder, every tick."""
    from cosmos_lang.lang.api import compile_source
    from cosmos_lang.runtime.executor import Executor

    plan = compile_source(PROGRAM, "bench.cos")
    per_ms, rtf = [], []
    for _ in range(repeats):
        executor = Executor(plan)  # the plant and the controller are built outside the timing
        start = time.perf_counter()
        result, _ = executor.run()
        wall = time.perf_counter() - start
        if not result.ok:
            raise RuntimeError(f"the bench program failed: {result.message}")
        per_ms.append(wall / (result.simulated_s * 1e3) * 1e6)
        rtf.append(result.simulated_s / wall)
    us, factor = statistics.median(per_ms), statistics.median(rtf)
    return [
        BenchRow("a task program under cosmos run (approach, press 10 N, slide): one simulated ms", us, "us", us / step_us),
        BenchRow("  the same, as a multiple of the controller loop alone (10 s task above)", us / loop_us, "x", us / loop_us,
                 f"<= {PROGRAM_X:g}x the loop alone", bool(us <= PROGRAM_X * loop_us), floor="the loop alone"),
        BenchRow("real-time factor of that program (reported: the machine's load sets it)", factor, "sim s / wall s", None),
    ]


def contact_rows(repeats: int) -> list[BenchRow]:
    """Pressing 10 N and sliding among obstacles: the cost of force control and FIRAS."""
    costs = contact_task_costs((1, 3, 10, 30), repeats)
    full_3, step_3 = costs[3]
    rows = [
        BenchRow(
            "one simulated ms, 3 obstacles and a force-controlled axis (press and slide)",
            full_3,
            "us",
            full_3 / step_3,
            "<= 8x mj_step",
            bool(full_3 <= 8 * step_3),
        )
    ]
    for n, (full, step) in costs.items():
        met = bool(full <= 2 * full_3) if n == 30 else None
        target = "<= 2x the cost with 3" if n == 30 else ""
        rows.append(BenchRow(f"  with {counted(n, 'obstacle')}: one simulated ms / the cost with 3", full / full_3, "x", full / step, target, met))
    return rows


def to_dict(rows: list[BenchRow]) -> list[dict]:
    return [asdict(r) for r in rows]
