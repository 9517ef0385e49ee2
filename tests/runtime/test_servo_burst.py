"""The compiled run of servo ticks (runtime/servo_burst.py) computes what the tick-by-tick loop does, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.errors import SimulationError
from cosmos_lang.geometry import Pose
from cosmos_lang.plant import Plant, Scene
from cosmos_lang.robot import Puma560
from cosmos_lang.runtime.servo_loop import ServoLoop
from cosmos_lang.runtime.two_rate import run_two_rate
from cosmos_lang.setpoints import CartesianSample, ControllerConfig, MotionLimits, StraightLine
from cosmos_lang.plant import compiled_step
from cosmos_lang.setpoints.compliance import Compliance

pytestmark = pytest.mark.skipif(not compiled_step.AVAILABLE, reason="no compiled step here (NUMBA_DISABLE_JIT, or no MuJoCo library)")

Q0 = np.radians([0, 45, -160, 0, 45, 0])
FIELDS = ("time_s", "q_rad", "qd_rad_s", "tau_Nm", "tau_unsaturated_Nm", "saturated", "position_m", "rotation", "error",
          "wrench", "selection", "obstacle_torque_Nm", "parameter_ticks", "clearance_m", "state")


def both_loops(monkeypatch, make_plant, controller, setpoint, duration_s, q0, **kwargs):
    """(compiled trace, tick-by-tick trace, compiled plant, tick-by-tick plant) of the same run from q0."""
    runs = []
    for compiled in (True, False):
        with monkeypatch.context() as patch:
            calls = []
            run_ticks = ServoLoop.run_ticks
            patch.setattr(ServoLoop, "run_ticks", lambda self, *a: calls.append(1) or run_ticks(self, *a))
            if not compiled:
                patch.setattr(ServoLoop, "burst_ready", property(lambda self: False))
            plant = make_plant()
            plant.reset(q0)
            runs.append((run_two_rate(plant, controller, setpoint, duration_s, **kwargs), plant, len(calls)))
    (compiled, plant_c, compiled_calls), (python, plant_p, python_calls) = runs
    # else the comparison would compare the Python loop with itself
    assert (compiled_calls, python_calls) == (1, 0), "the compiled loop ran in the first run only"
    return compiled, python, plant_c, plant_p


def assert_identical(a, b, plant_a, plant_b):
    for field in FIELDS:
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert np.array_equal(plant_a.q, plant_b.q) and np.array_equal(plant_a.qd, plant_b.qd)
    assert plant_a.time_s == plant_b.time_s


def test_a_straight_line_on_the_puma_is_the_same_bit_for_bit(monkeypatch):
    arm = Puma560("peg")
    T0 = arm.tool_pose(Q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.10, -0.05, 0.08]
    move = StraightLine(Pose.from_matrix(T0), Pose.from_matrix(T1), MotionLimits(0.2, 1.0, 1.0, 4.0), "minimum_jerk")
    table = move.tabulate(np.arange(0.0, move.duration_s, 0.001))
    a, b, pa, pb = both_loops(monkeypatch, lambda: Plant(Scene(tool="peg")), OperationalSpaceController(arm), table,
                              move.duration_s + 0.3, Q0)
    assert a.parameter_ticks.sum() == -(-len(a.time_s) // 4)  # 250 Hz of 1 kHz, the first tick included
    assert_identical(a, b, pa, pb)


def test_a_slow_servo_with_a_force_axis_and_several_plant_steps_per_tick(monkeypatch):
    """125 Hz / 40 Hz: eight plant steps per tick, evaluations on an irregular grid; z a force axis."""
    arm = Puma560("probe")
    controller = OperationalSpaceController(arm, ControllerConfig(servo_rate_hz=125, parameter_rate_hz=40))
    hold = CartesianSample.at_rest(Pose.from_matrix(arm.tool_pose(Q0)))
    compliance = Compliance(frame=Pose.from_matrix(arm.tool_pose(Q0)), force_axes=(False, False, True, False, False, False),
                            wrench_N=(0.0, 0.0, 2.0, 0.0, 0.0, 0.0))
    a, b, pa, pb = both_loops(monkeypatch, lambda: Plant(Scene(tool="probe")), controller, hold, 1.0, Q0,
                              compliance=compliance, task_time_s=0.37)
    assert not np.array_equal(a.q_rad[0], a.q_rad[-1])  # the force axis moved the arm: not a trivial hold
    assert_identical(a, b, pa, pb)


def errors_of_both_loops(monkeypatch, run, match: str) -> list[str]:
    """The SimulationError messages of `run(plant)` (on a fresh PUMA plant at Q0), compiled and tick by tick."""
    messages = []
    for compiled in (True, False):
        with monkeypatch.context() as patch:
            if not compiled:
                patch.setattr(ServoLoop, "burst_ready", property(lambda self: False))
            plant = Plant(Scene(tool="peg"))
            plant.reset(Q0)
            with pytest.raises(SimulationError, match=match) as raised:
                run(plant)
            messages.append(str(raised.value))
    return messages


def test_a_diverging_simulation_raises_as_the_tick_loop_does(monkeypatch):
    arm = Puma560("peg")
    hold = CartesianSample.at_rest(Pose.from_matrix(arm.tool_pose(Q0)))

    def run(plant):
        controller = OperationalSpaceController(arm)
        run_two_rate(plant, controller, hold, 0.013)
        plant.set_state(Q0, np.full(6, 1e12))  # a runaway state: MuJoCo warns and resets at the next step
        run_two_rate(plant, controller, hold, 0.1)

    compiled, python = errors_of_both_loops(monkeypatch, run, "diverged after t = 0.0130 s")
    assert compiled == python


def test_a_bad_torque_in_the_middle_of_a_burst_raises_as_the_tick_loop_does(monkeypatch):
    """A NaN feedforward at tick 6 (the third tick of the second burst): the same error, at the same time."""
    arm = Puma560("peg")
    T0 = arm.tool_pose(Q0)
    line = StraightLine(Pose.from_matrix(T0), Pose.from_matrix(T0), MotionLimits(0.2, 1.0, 1.0, 4.0), "minimum_jerk")
    table = line.tabulate(np.arange(0.0, 0.05, 0.001))
    table.accelerations[6:, 0] = np.nan
    compiled, python = errors_of_both_loops(monkeypatch, lambda plant: run_two_rate(plant, OperationalSpaceController(arm), table, 0.05),
                                            "torque command must be 6 finite numbers")
    assert "t = 0.0060 s" in compiled
    assert compiled == python


def test_near_an_arena_overflow_the_rest_runs_tick_by_tick(monkeypatch):
    """MuJoCo's fatal errors reach Python only through its bindings: near one, no compiled ticks, the same run."""
    arm = Puma560("peg")
    hold = CartesianSample.at_rest(Pose.from_matrix(arm.tool_pose(Q0)))
    reference = Plant(Scene(tool="peg"))
    reference.reset(Q0)
    expected = run_two_rate(reference, OperationalSpaceController(arm), hold, 0.1)
    plant = Plant(Scene(tool="peg"))
    plant.reset(Q0)
    used = iter([0.1, 0.1, 0.9])  # the third chunk finds the arena nearly full
    monkeypatch.setattr(Plant, "arena_used", lambda self: next(used, 0.9))
    ticked = []
    tick = ServoLoop.tick
    monkeypatch.setattr(ServoLoop, "tick", lambda self, *a, **k: ticked.append(1) or tick(self, *a, **k))
    trace = run_two_rate(plant, OperationalSpaceController(arm), hold, 0.1)
    assert len(ticked) == 100 - 8  # two bursts of four ticks, then tick by tick
    for field in FIELDS:
        assert np.array_equal(getattr(trace, field), getattr(expected, field)), field


def test_only_the_ideal_plant_without_per_tick_python_runs_compiled():
    from cosmos_lang.control.avoidance import Avoidance
    from cosmos_lang.plant.plant_spec import load_plant_spec

    arm = Puma560("peg")
    controller = OperationalSpaceController(arm)
    assert ServoLoop(Plant(Scene(tool="peg")), controller).burst_ready
    realistic = Plant(Scene(tool="peg", plant_spec=load_plant_spec("realistic"), seed=1))
    assert not ServoLoop(realistic, controller).burst_ready
    assert not ServoLoop(Plant(Scene(tool="peg")), controller, Avoidance(arm, [])).burst_ready


def test_the_pandas_smooth_friction_runs_tick_by_tick():
    """numpy's tanh and the compiled one differ in the last bits: a compiled Panda would not compute the same."""
    from cosmos_lang.robot import Arm
    from cosmos_lang.robot.params import built_in_params_path, load_arm_params

    params = load_arm_params(built_in_params_path("panda"))
    plant = Plant(Scene(params=params, tool="probe"))
    assert plant.compiled_handles() is None
    assert not ServoLoop(plant, OperationalSpaceController(Arm("probe", params))).burst_ready
