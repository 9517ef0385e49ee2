"""`Executor`: runs a plan on the simulated PUMA, instruction by instruction, tick by tick.

Motion segments run through `run_segment` (segment_runner.py); the executor
follows branches and jumps, captures poses, checks expectations, prints, and
turns whatever ends the run (the end of the plan, `stop`, a failure, a fault,
Ctrl-C, a bug of ours) into a `RunResult` and a `Recording` of every tick so far.
A bug (any exception that is not a `CosmosError`) ends the run with one line for
the user and its traceback kept in `RunResult.traceback` and `meta["traceback"]`.
"""

from __future__ import annotations

import time
import traceback
from typing import Callable

import numpy as np

from cosmos_lang import __version__
from cosmos_lang.control import kernel_layout as K
from cosmos_lang.errors import CosmosError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan as P
from cosmos_lang.recording.meta import RecordingMeta, RunStamp
from cosmos_lang.recording.recording import Recording
from cosmos_lang.robot.params import ArmParams
from cosmos_lang.runtime import outcome as O
from cosmos_lang.runtime.outcome import SegmentOutcome, RunStatus
from cosmos_lang.runtime.build import Setup, build
from cosmos_lang.runtime.conditions import Sensed, observed, predicate, reader, shown
from cosmos_lang.runtime.recorder import EventKind, Recorder
from cosmos_lang.runtime.segment_runner import SegmentRunner
from cosmos_lang.runtime.servo_loop import ServoLoop
from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.runtime.targets import resolve_pose
from cosmos_lang.wording import counted

BLENDABLE = (P.SegmentKind.LINE, P.SegmentKind.PATH)  # what a blend hands over between: motions along a path

DEFAULT_DURATION_LIMIT_S = 600.0  # [s] of simulated time: a run that has not ended by then is stopped


class Executor:
    """One run of `plan`.

    `on_tick(t, instruction, line)` is called every servo tick (progress display),
    `on_result` with each segment's and expectation's result as it comes;
    so is `observer.tick(t, recorder)` for each of `observers` (a live view reads
    `recorder.latest()` when it is time to draw). `speed` paces the run: simulated
    seconds per wall-clock second (1.0 = real time; None, the default, as fast as
    it goes; `realtime=True` is speed 1). `setup` runs the plan on an arm that
    exists already (the REPL's): it is not reset, the clock starts at
    `start_time_s`, and `settle=False` skips holding the start and zeroing the sensor;
    `resume` (what `carried()` returned after an earlier run on that arm) goes on from
    that run's servo state: the sensor's bias, a selection blending out of a compliance
    block in its frame, a force axis fading its desired wrench; `flags` are the labels
    earlier runs set (`until ... as NAME`), as the program's `if NAME` will read them;
    `stamp` says which run this is, in the recording's meta (`runtime.api.run_plan` gives one).
    """

    def __init__(
        self,
        plan: P.Plan,
        *,
        params: ArmParams | None = None,
        duration_limit_s: float = DEFAULT_DURATION_LIMIT_S,
        realtime: bool = False,
        speed: float | None = None,
        on_tick: Callable[[float, int, int], None] | None = None,
        on_print: Callable[[str], None] | None = None,
        on_result: Callable[[object], None] | None = None,
        observers=(),
        setup: Setup | None = None,
        start_time_s: float = 0.0,
        settle: bool = True,
        resume: tuple | None = None,
        flags: dict[str, bool] | None = None,
        stamp: RunStamp | None = None,
        plant_spec: PlantSpec = IDEAL,
        seed: int = 0,
        as_built=None,
    ):
        if not duration_limit_s > 0:
            raise CosmosError(f"the duration limit must be > 0 s, got {duration_limit_s}")
        if speed is None and realtime:
            speed = 1.0
        if speed is not None and not speed > 0:
            raise CosmosError(f"the speed must be > 0, got {speed}")
        self.plan = plan
        self.setup = setup if setup is not None else build(plan, params, plant_spec, seed, as_built)
        self.loop = ServoLoop(self.setup.plant, self.setup.controller, self.setup.avoidance, plan.obstacles,
                              interface=self.setup.interface, observer=self.setup.observer)
        self.setup.interface, self.setup.observer = self.loop.interface, self.loop.observer
        self.recorder = Recorder(plan.obstacles, self.setup.controller.layout)
        self.on_print = on_print
        self.on_result = on_result  # each SegmentResult and ExpectationResult as it comes (the REPL's report)
        self.settle = settle
        self.stamp = stamp
        self.runner = SegmentRunner(self, duration_limit_s, speed, on_tick, observers, start_time_s)
        if resume is not None:
            self.runner.state, self.runner.compliance = resume
        if flags:
            self.runner.sensed.flags.update(flags)
        self.result = O.RunResult(program=plan.filename, status=RunStatus.SUCCESS, message="")

    def carried(self) -> tuple:
        """What a following run on the same arm resumes from (`Executor(..., resume=...)`)."""
        return self.runner.state, self.runner.compliance

    # ------------------------------------------------------------ the run
    def run(self) -> tuple[O.RunResult, Recording]:
        """Run to the end (or the first failure); never raises for what happens on the robot."""
        wall0 = time.perf_counter()
        try:
            if self.settle:
                self.runner.start()
            self._instructions()
        except KeyboardInterrupt as stop:  # Ctrl-C, or SIGTERM/SIGHUP raised as one by cli/interrupts.py (named in str)
            self._fail(RunStatus.INTERRUPTED, f"interrupted ({stop or 'Ctrl-C'})", self.runner.instruction, EventKind.INTERRUPTED)
        except CosmosError as error:
            hint = f" ({error.hint})" if error.hint else ""
            self._fail(RunStatus.FAILED, f"fault: {error.message}{hint}", self.runner.instruction, EventKind.FAULT)
        except Exception as error:  # a bug of ours: say so in one line, keep its traceback and the recording
            self.result.traceback = "".join(traceback.format_exception(error))
            self._fail(RunStatus.FAILED, O.internal_error(error), self.runner.instruction, EventKind.FAULT)
        pc = self.runner.instruction
        self.runner.end_saturation(pc, self._line(pc))  # the run's end ends a stretch of saturation too
        # a saturation event is noted when its stretch ends, with the time it began: put it in its place
        self.recorder.events.sort(key=lambda event: event["time_s"])
        r = self.result
        failed_expectations = [e for e in r.expectations if not e.passed]
        if r.status == RunStatus.SUCCESS and failed_expectations:
            e = failed_expectations[0]
            r.status, r.message = RunStatus.FAILED, f"{counted(len(failed_expectations), 'expectation')} failed, first at line {e.line}: {e.text}"
        if r.status == RunStatus.SUCCESS and not r.message:
            r.message = f"done: {counted(len(r.segments), 'segment')}, {counted(len(r.expectations), 'expectation')} met"
        r.simulated_s, r.wall_s = self.runner.t, time.perf_counter() - wall0
        return r, self.recorder.recording([vars(e) for e in r.expectations], self._meta())

    def _instructions(self) -> None:
        """Run the plan from its first instruction until it ends, fails or stops."""
        instructions, pc = self.plan.instructions, 0
        while pc is not None and pc < len(instructions):
            self.runner.instruction = pc
            pc = self._step(pc, instructions[pc])

    def _step(self, pc: int, instruction: P.Instruction) -> int | None:
        """Run instruction `pc`; the index of the next one, or None if the run ends here."""
        match instruction:
            case P.Segment():
                return self._segment(pc, instruction)
            case P.Branch(condition=condition, target=target):
                return pc + 1 if predicate(condition)(self.runner.sensed) else target
            case P.Jump(target=target):
                return target
            case P.Capture(name=name):
                self.runner.sensed.captured[name] = self.runner.measured_pose()
                self._event(EventKind.CAPTURE, pc, f"here {name}")
            case P.Expect():
                self._expect(pc, instruction)
            case P.Print():
                self._print(pc, instruction)
            case P.SetVariable(name=name, value=value):
                sensed = self.runner.sensed
                sensed.variables[name] = reader(value)(sensed)
            case P.Halt(span=span):
                self._fail(RunStatus.FAILED, f"line {span.line}: the program stopped (`stop`)", pc, EventKind.STOP)
                return None
            case _:  # an instruction the compiler makes and the executor does not know: a bug of ours
                raise TypeError(f"the executor has no case for a {type(instruction).__name__} instruction")
        return pc + 1

    # ------------------------------------------------------------ instructions
    def _segment(self, pc: int, segment: P.Segment) -> int | None:
        following = self._blended(pc)
        results = self.runner.run(pc, segment, following)
        for result in results:
            self.result.segments.append(result)
            if self.on_result is not None:
                self.on_result(result)
        result = results[-1]
        if not result.failed:
            return result.instruction + 1
        # the segment's `end` event says how it ended: no event of the run's end
        if result.outcome == SegmentOutcome.INTERRUPTED:  # not "INTERRUPTED: line 3: interrupted: Ctrl-C"
            self._fail(RunStatus.INTERRUPTED, f"stopped at line {result.line} by {result.detail}", pc, None)
        else:
            self._fail(RunStatus.FAILED, f"line {result.line}: {result.outcome}: {result.detail}", pc, None)
        return None

    def _blended(self, pc: int) -> tuple:
        """The segments right after `pc` that its blend (and theirs) hands over to: one path with it.

        A segment hands over when it has a blend, no `until` or timeout of its own, and the next
        instruction is a line or path segment in the same compliance under the same guards.
        """
        instructions, chain = self.plan.instructions, []
        first = last = instructions[pc]
        while (last.blend_m > 0 and last.kind in BLENDABLE and not last.stops and last.timeout_s is None
               and pc + 1 < len(instructions)):
            nxt = instructions[pc + 1]
            if not (isinstance(nxt, P.Segment) and nxt.kind in BLENDABLE and nxt.compliance == first.compliance
                    and nxt.guards == first.guards):
                break
            pc, last = pc + 1, nxt
            chain.append((pc, nxt))
        return tuple(chain)

    def _expect(self, pc: int, e: P.Expect) -> None:
        sensed = self.runner.sensed
        passed = bool(predicate(e.condition)(sensed))
        result = O.ExpectationResult(e.span.line, e.text, passed, observed(e.condition, sensed), self.runner.t)
        self.result.expectations.append(result)
        if self.on_result is not None:
            self.on_result(result)
        self._event(EventKind.EXPECT, pc, f"{e.text}: {'ok' if passed else 'FAILED'} ({result.observed})", passed=passed)

    def _print(self, pc: int, p: P.Print) -> None:
        parts, sensed = [], self.runner.sensed
        for item in p.items:
            match item:
                case str():
                    parts.append(item)
                case P.PrintCondition(condition=condition):
                    parts.append(str(predicate(condition)(sensed)).lower())
                case P.PrintValue(value=value, unit=unit):
                    parts.append(shown(reader(value)(sensed), unit))
                case P.CapturedTarget():
                    pose = resolve_pose(item, sensed.captured)
                    parts.append("frame at (" + ", ".join(f"{1e3 * v:.1f}" for v in pose.position) + ") mm")
                case P.DistanceValue() | P.ClearanceValue() | P.PositionValue():
                    parts.append(f"{reader(item)(sensed) * 1e3:.1f} mm")
                case P.WrenchValue(kind=kind):
                    parts.append(f"{reader(item)(sensed):.2f} {'N' if kind is P.WrenchKind.FORCE else 'N m'}")
                case _:
                    raise TypeError(f"print has no case for a {type(item).__name__}")
        text = " ".join(parts)
        self.result.printed.append(text)
        self._event(EventKind.PRINT, pc, text)
        if self.on_print is not None:
            self.on_print(text)

    # ------------------------------------------------------------ bookkeeping
    def _line(self, pc: int) -> int:
        return self.plan.instructions[pc].span.line if 0 <= pc < len(self.plan.instructions) else 0

    def _event(self, kind: EventKind, pc: int, message: str, **details) -> None:
        self.recorder.event(self.runner.t, kind, pc, self._line(pc), message, **details)

    def _fail(self, status: RunStatus, message: str, pc: int, event: EventKind | None) -> None:
        """End the run with `status`; `event`: the kind of the event that notes it (None: noted already)."""
        self.result.status, self.result.message = status, message
        if event is not None:
            self._event(event, pc, message)

    def _meta(self) -> RecordingMeta:
        r = self.result
        return RecordingMeta.of(self.plan, cosmos_version=__version__, status=r.status, message=r.message,
                                traceback=r.traceback, summary=r.to_dict(), run=self.stamp, plant=self._plant_meta())

    def _plant_meta(self) -> dict:
        setup = self.setup
        meta = {"name": setup.plant_spec.name, "seed": setup.seed}
        if not setup.plant_spec.is_ideal:
            meta["spec"] = setup.plant_spec.to_dict()
            meta["draw"] = None if setup.draw is None else setup.draw.to_dict()
            wrist = setup.interface.wrist if setup.interface is not None else None
            if wrist is not None:
                meta["wrist_sensor_bias"] = [float(b) for b in wrist.bias]
        if setup.as_built:  # the cell where the simulation differs from the program's declarations (a sweep's trial)
            meta["as_built"] = {"poses": {name: {"position_m": list(p.position_m), "quat_wxyz": list(p.quat_wxyz)}
                                          for name, p in setup.as_built.poses.items()},
                                "friction": dict(setup.as_built.friction)}
        if setup.identification is not None:  # what the controller's calibration measured (its model)
            meta["identified"] = setup.identification.to_dict()
        return meta


def sensed_from(out: np.ndarray, sensed: Sensed) -> None:
    """Update `sensed` in place from a tick's log line."""
    sensed.wrench_world = out[K.O_WRENCH_WORLD : K.O_WRENCH_WORLD + 6].copy()
    sensed.position_m = out[K.O_POS : K.O_POS + 3].copy()
    sensed.rotation = out[K.O_ROT : K.O_ROT + 9].reshape(3, 3).copy()


def measured(out: np.ndarray) -> Pose:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = out[K.O_ROT : K.O_ROT + 9].reshape(3, 3), out[K.O_POS : K.O_POS + 3]
    return Pose.from_matrix(T)
